"""Fault cases: every way of losing data or misleading the user that issue 21 lists, run as its test.

Each case is one test (``tests/...::name``) that reproduces the fault and checks the behaviour
wanted instead: an interrupted campaign loses nothing and starts nothing more, workers die with
their parent, one writer per output folder, byte-identical logs, atomic logs and reports, a full
disk, extracted FMUs, damaged logs, wrong-dimension values, seeds, unconnected inputs, duration and
step, names, misleading errors, Dask TLS. A case is *clean* when its test passes; a skipped case
(no root for the small tmpfs, no built FMUs, no openssl) is not.

Prints one line per case, the figures ``fault_cases_clean_count`` and ``fault_cases_total``
(counts, not timings; recorded in ``bench/results/faults.json`` unless ``--no-record``), then last
``fault_cases_clean: K/N`` (N = K when every case is clean).
Run: ``.venv/bin/python bench/faults.py [-k WORD] [--no-record]``.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT / "bench")]

from machine import describe  # noqa: E402
from recording import Figures, add_record_option  # noqa: E402

#: (what the case is, the test file, the test: every item of a parametrised test must pass)
CASES: tuple[tuple[str, str, str], ...] = (
    ('Ctrl-C: runs in progress interrupted, no queued run starts, resume reruns them',
     'tests/campaign/test_campaign_interrupt.py',
     'test_ctrl_c_records_runs_in_progress_as_interrupted_and_starts_no_queued_run'),
    ('KeyboardInterrupt in a run (serial): interrupted, resumed',
     'tests/campaign/test_campaign_resume.py',
     'test_resume_after_keyboard_interrupt[serial]'),
    ('KeyboardInterrupt in a run (local pool): interrupted, resumed',
     'tests/campaign/test_campaign_resume.py',
     'test_resume_after_keyboard_interrupt[local-pool]'),
    ('Ctrl-C during the trim: not cached as a failed trim',
     'tests/campaign/test_campaign_trim.py',
     'test_an_interrupt_during_the_trim_is_not_stored_as_a_failed_trim'),
    ('kill -9 of the campaign: pool workers die with it',
     'tests/campaign/test_campaign_interrupt.py',
     'test_the_pool_workers_die_with_a_killed_campaign_process'),
    ('kill -9 of the campaign: resume runs only the missing runs',
     'tests/campaign/test_campaign_resume.py',
     'test_resume_after_the_campaign_process_is_killed'),
    ('records of another campaign instance: ignored, reported, rerun',
     'tests/campaign/test_campaign_interrupt.py',
     'test_records_of_another_campaign_instance_are_ignored_reported_and_rerun'),
    ('restart: a new campaign instance tags every record',
     'tests/campaign/test_campaign_interrupt.py',
     'test_a_restart_gets_a_new_instance_and_tags_every_record'),
    ('second campaign on a folder in use: fails at once naming the holder',
     'tests/campaign/test_campaign_interrupt.py',
     'test_a_second_campaign_on_a_folder_in_use_fails_at_once_naming_the_holder'),
    ('lock left by a dead process: taken over',
     'tests/campaign/test_campaign_interrupt.py',
     'test_a_lock_left_by_a_dead_process_is_taken_over'),
    ('byte-identical logs on two backends (trim memo and trim cache)',
     'tests/campaign/test_campaign_log_bytes.py',
     'test_the_same_run_on_two_backends_writes_identical_log_bytes'),
    ('failed rerun keeps the complete log and its own partial log',
     'tests/upset/test_upset_run_files.py',
     'test_a_failed_rerun_keeps_the_complete_log_and_leaves_its_partial_log'),
    ('full disk: one clear error naming the file',
     'tests/upset/test_upset_run_files.py',
     'test_a_full_disk_is_one_clear_error_naming_the_file'),
    ('extracted FMUs: shared cache, nothing left by a crash',
     'tests/master/test_master_fmu_cache.py',
     'test_extracted_fmus_are_shared_by_processes_and_a_crash_leaves_no_temporary_folder'),
    ('damaged log: read up to the damage with a warning',
     'tests/master/test_master_log_damage.py',
     'test_a_damaged_chunk_is_read_up_to_the_damage_with_a_warning_giving_where'),
    ('damaged log: upset report says what it salvaged',
     'tests/master/test_master_log_damage.py',
     'test_upset_report_says_what_it_salvaged_from_a_damaged_log'),
    ('non-MCAP file given to report: says so',
     'tests/master/test_master_log_damage.py',
     'test_upset_report_of_a_file_that_is_not_mcap_says_so'),
    ('non-MCAP file given to replay: says so',
     'tests/upset/test_upset_errors.py',
     'test_replay_of_a_file_that_is_not_mcap_says_so'),
    ("reaction_delay = '1 kg' / --set ... = 3 ft: error naming both units",
     'tests/upset/test_upset_values.py',
     'test_a_parameter_quantity_of_the_wrong_dimension_names_the_parameter_and_both_units'),
    ('wrong-dimension parameter in a scenario file: refused before the run',
     'tests/upset/test_upset_values.py',
     'test_a_scenario_parameter_of_the_wrong_dimension_is_refused_before_the_run'),
    ('wrong-dimension grid value in a campaign: refused',
     'tests/upset/test_upset_values.py',
     'test_a_campaign_grid_value_of_the_wrong_dimension_is_refused'),
    ('seed 4294967297 in a scenario: refused, quoted',
     'tests/upset/test_upset_values.py',
     'test_a_seed_outside_31_bits_is_refused_with_the_value_quoted'),
    ('seed given for a run: refused, quoted',
     'tests/upset/test_upset_values.py',
     'test_a_seed_given_for_a_run_is_checked_and_quoted'),
    ('duration 0, 1e-9, 1e12 s, a step not dividing: errors with the limits',
     'tests/upset/test_upset_values.py',
     'test_a_duration_or_step_out_of_limits_is_an_error_with_the_limits'),
    ('run duration the step does not divide: refused',
     'tests/upset/test_upset_values.py',
     'test_a_run_duration_that_the_step_does_not_divide_is_refused'),
    ("scenario names '..', '/', '': refused",
     'tests/upset/test_upset_values.py',
     'test_scenario_names_that_are_not_file_names_are_refused'),
    ("campaign names '..', '/', '': refused",
     'tests/upset/test_upset_values.py',
     'test_campaign_names_that_are_not_file_names_are_refused'),
    ('unconnected input: warning, error with --strict-inputs',
     'tests/upset/test_upset_check_inputs.py',
     'test_an_unconnected_input_is_a_warning_or_with_strict_inputs_an_error'),
    ('FMU without a binary for this platform: reported',
     'tests/upset/test_upset_check_inputs.py',
     'test_an_fmu_without_a_binary_for_this_platform_is_reported'),
    ('unreachable trim names initial.airspeed',
     'tests/upset/test_upset_errors.py',
     'test_an_unreachable_trim_names_the_initial_condition_not_the_unit_parameter'),
    ('FMI 3 FMU named as FMI 3',
     'tests/upset/test_upset_errors.py',
     'test_an_fmi3_fmu_is_named_as_fmi3'),
    ('replay without a system names --system',
     'tests/upset/test_upset_errors.py',
     'test_replay_without_a_system_names_the_option_that_gives_it'),
    ('missing, empty, truncated source data in upset build: one error naming the file',
     'tests/upset/test_upset_build_errors.py',
     'test_damaged_source_data_is_one_error_naming_the_file'),
    ('unreachable Dask scheduler: error after the stated timeout',
     'tests/campaign/test_campaign_dask_tls.py',
     'test_an_unreachable_scheduler_is_an_error_after_the_stated_timeout'),
    ('tls:// without a TLS configuration: says what is missing',
     'tests/campaign/test_campaign_dask_tls.py',
     'test_a_tls_address_without_a_tls_configuration_says_what_is_missing'),
    ('campaign through a TLS scheduler (self-signed certificate)',
     'tests/campaign/test_campaign_dask_tls.py',
     'test_a_campaign_runs_through_a_tls_scheduler'),
)


def _outcomes(report: Path) -> dict[str, list[str]]:
    """Test node id -> the outcome of each of its test items (by its full name and without its
    parameters)."""
    outcomes: dict[str, list[str]] = {}
    for case in ET.parse(report).getroot().iter("testcase"):
        path = case.get("classname", "").replace(".", "/")
        name = case.get("name", "")
        outcome = "passed"
        for child in case:
            if child.tag in ("failure", "error"):
                outcome = "failed"
            elif child.tag == "skipped":
                outcome = "skipped"
        outcomes.setdefault(f"{path}.py::{name}", []).append(outcome)
        if "[" in name:
            outcomes.setdefault(f"{path}.py::{name.split('[')[0]}", []).append(outcome)
    return outcomes


def _state(file: str, name: str, outcomes: dict[str, list[str]]) -> str:
    """clean (every item of the test passed), failed, skipped or not run."""
    found = outcomes.get(f"{file}::{name}", [])
    if not found:
        return "not run"
    for state in ("failed", "skipped"):
        if state in found:
            return state
    return "clean"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-k", dest="keyword", help="only the cases whose description contains this")
    add_record_option(parser)
    args = parser.parse_args(argv)
    args.no_record = args.no_record or bool(args.keyword)  # a subset is not the figure
    cases = [c for c in CASES if not args.keyword or args.keyword.lower() in c[0].lower()]
    with tempfile.TemporaryDirectory(prefix="faults_") as scratch:
        report = Path(scratch) / "junit.xml"
        nodes = dict.fromkeys(f"{file}::{name}" for _, file, name in cases)
        subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                        f"--junitxml={report}", *nodes], cwd=ROOT, check=False, stdout=subprocess.DEVNULL)
        outcomes = _outcomes(report) if report.exists() else {}
    print(describe())
    clean = 0
    for description, file, name in cases:
        state = _state(file, name, outcomes)
        clean += state == "clean"
        print(f"  {state:8s} {description}")
    figures = Figures("faults")
    figures.add("fault_cases_clean_count", clean, 0)
    figures.add("fault_cases_total", len(cases), 0)
    figures.finish(record=not args.no_record)
    print(f"fault_cases_clean: {clean}/{len(cases)}")
    return 0 if clean == len(cases) else 1


if __name__ == "__main__":
    sys.exit(main())
