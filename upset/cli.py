"""The ``upset`` command line: build the FMUs, write and check systems, run scenarios and systems.

::

    upset build [--force] [--only UNIT ...]          FMUs into build/fmus/, then build/default.ssp
    upset system write [--toml F] [--ssd F]          scenarios/systems/default.ssd from the TOML
    upset check SYSTEM.ssd|.ssp [--use U=F.fmu] [--map F.toml]
    upset sim SYSTEM.ssd|.ssp [--stop S] [--step H] [--start S] [--set C.V=VALUE ...] [--out LOG.mcap]
    upset run SCENARIO.toml [--variant V] [--seed N] [--duration S] [--use U=F.fmu ...]
              [--map F.toml ...] [--set TARGET=VALUE ...] [--out DIR] [--no-trim] [--no-report]
    upset replay LOG.mcap --component UNIT [--use UNIT=F.fmu] [--out F.mcap]
    upset fly SCENARIO.toml [--duration S] [--port P] [--speed X] [--rt-priority N] [--flightgear HOST:PORT]
              [--motion HOST:PORT] [--origin LAT,LON[,ELEV]] [--events-on-time] [--out DIR] [--no-report]
    upset campaign CAMPAIGN.toml [--workers N | --cluster local:N | --scheduler ADDR] [--out DIR]
    upset report LOG.mcap|CAMPAIGN_DIR [-o PAGE] [--csv DIR] [--parquet DIR]
    upset linearize SCENARIO.toml|FC2 [--variant V] [--step H] [--use U=F.fmu ...] [--map F.toml] [--json]

Global options: ``--version``; ``-q`` (no progress line, no summary: only what was written and the
errors) and ``-v`` (also the traceback of an error).

``--use unit=path.fmu`` replaces a component's FMU; ``--map file.toml`` maps the system's variable
names to the new FMU's (``old = "new"`` for a single ``--use``, or ``[unit]`` tables).
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import signal
import sys
import tomllib
import traceback
from functools import cache
from importlib import metadata as importlib_metadata
from pathlib import Path

from master.checks import SystemCheckError, check_input_policy, check_system, missing_binaries
from master.instances import ENGINE_ENV, ENGINES
from master.interface import InterfaceError, read_interface
from master.logging import LogError
from master.ordering import AlgebraicLoopError, schedule
from master.replay import ReplayError, replay
from master.runner import RunError, SetupError, Swap, apply_swaps, progress_printer, run_system
from master.ssp import SspError, read_ssd, read_ssp
from upset.build import BuildError, build_all, built_core
from upset.paths import DEFAULT_BUILD_DIR, FMUS_ROOT, OUT_ROOT
from upset.scenario import ScenarioError, load_scenario
from upset.scenario_run import (
    CampaignTrimError,
    DiskFullError,
    ParameterUnitError,
    RunFailedError,
    RunInterruptedError,
    apply_values,
    run_scenario,
)
from upset.system_file import DEFAULT_SSD, DEFAULT_TOML, write_default_ssd, write_system_ssp
from upset.targets import value_in_si
from upset.trim import TrimError

#: Where the aero unit lists its model variants (``VARIANTS = (...)``), the one source of their names.
AERO_VARIANTS_FILE = FMUS_ROOT / "aero" / "upset_aero" / "variants.py"
QUIET, NORMAL, VERBOSE = 0, 1, 2


@cache
def aero_variants(path: Path = AERO_VARIANTS_FILE) -> tuple[str, ...]:
    """The aero unit's variant names, read from its ``VARIANTS`` tuple without importing the unit."""
    try:
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    except (OSError, SyntaxError) as exc:
        raise SystemExit(f"upset: cannot read the aero variants from {path}: {exc}") from exc
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "VARIANTS" for t in node.targets):
            return tuple(ast.literal_eval(node.value))
    raise SystemExit(f"upset: {path} defines no VARIANTS tuple")


def package_version() -> str:
    """The installed version of the project (``upset-sim``)."""
    try:
        return importlib_metadata.version("upset-sim")
    except importlib_metadata.PackageNotFoundError:
        return "unknown (not installed)"


def parse_swaps(uses: list[str], maps: list[str]) -> list[Swap]:
    """``["atmosphere=other.fmu"]`` and map files -> :class:`Swap` list."""
    swaps: dict[str, Swap] = {}
    for item in uses:
        unit, sep, path = item.partition("=")
        if not sep or not unit or not path:
            raise SystemExit(f"--use {item!r}: expected unit=path.fmu")
        swaps[unit] = Swap(unit, Path(path).resolve())
    for map_file in maps:
        try:
            data = tomllib.loads(Path(map_file).read_text())
        except (OSError, tomllib.TOMLDecodeError) as exc:
            raise SystemExit(f"--map {map_file}: {exc}") from exc
        flat = {k: v for k, v in data.items() if isinstance(v, str)}
        if flat:
            if len(swaps) != 1:
                raise SystemExit(f"--map {map_file}: a flat map needs exactly one --use; "
                                 "use [unit] tables otherwise")
            next(iter(swaps.values())).name_map.update(flat)
        for unit, table in data.items():
            if isinstance(table, dict):
                if unit not in swaps:
                    raise SystemExit(f"--map {map_file}: [{unit}] has no matching --use {unit}=...")
                swaps[unit].name_map.update({str(k): str(v) for k, v in table.items()})
    return list(swaps.values())


def _cmd_build(args) -> int:
    built = build_all(DEFAULT_BUILD_DIR, force=args.force, only=args.only or None)
    for unit, path in built.items():
        core = built_core(unit, DEFAULT_BUILD_DIR)
        print(f"{unit:12s} {path}  ({core['core']} core: {core['detail']})")
    write_default_ssd()
    system = read_ssd(DEFAULT_SSD)
    missing = [n for n in system.components if not system.source_path(n).exists()]
    if missing:
        print(f"default.ssp not written: FMUs missing for {', '.join(missing)}", file=sys.stderr)
    else:
        ssp = write_system_ssp(DEFAULT_SSD, DEFAULT_BUILD_DIR / "default.ssp", step=0.01)
        print(f"system       {ssp}")
    return 0


def _cmd_system(args) -> int:
    if args.action != "write":
        raise SystemExit(f"unknown system action {args.action!r} (write)")
    path = write_default_ssd(args.toml or DEFAULT_TOML, args.ssd or DEFAULT_SSD)
    print(path)
    return 0


def _cmd_check(args) -> int:
    system = apply_swaps(read_ssd(args.system), parse_swaps(args.use, args.map))
    fmus = {name: read_interface(system.source_path(name)) for name in system.components}
    report = check_system(system, fmus)
    no_binary = missing_binaries(fmus)
    if no_binary:
        raise SystemCheckError(no_binary)
    loose = check_input_policy(system, fmus, strict=args.strict_inputs)
    plan = schedule(fmus, system.connections)
    print(f"{system.name}: {len(system.components)} components, {len(system.connections)} connections OK")
    print(f"  state units (outputs first, inputs last): {' '.join(plan.state_units)}")
    print(f"  feedthrough units in order:               {' '.join(plan.feedthrough_units)}")
    for c in plan.delayed:
        print(f"  one-step delay: {c}")
    for conn, conv in report.conversions.items():
        print(f"  unit conversion on {conn}: x {conv.scale:g} + {conv.offset:g}")
    for warning in [*report.warnings, *loose]:
        print(f"  warning: {warning}")
    return 0


def _cmd_run(args) -> int:
    """Trim, fly and log one scenario, then write its report and figures and print the summary."""
    scenario = load_scenario(args.scenario)
    values = {} if args.variant is None else {"aero.variant": args.variant}   # --variant: aero's model
    values.update(parse_settings(args.set))
    scenario = apply_values(scenario, values, args.seed, args.duration)
    out = Path(args.out) if args.out else OUT_ROOT / scenario.name
    log_path = out / f"{scenario.name}.mcap"
    quiet = args.verbosity == QUIET
    if not quiet:
        print(f"run {scenario.name}: {scenario.duration:g} s at {scenario.step:g} s, seed {scenario.seed}",
              file=sys.stderr)
    interrupt = _InterruptFlag()
    try:
        with interrupt:
            info = run_scenario(scenario, log_path, reuse="reinstantiate", trim=not args.no_trim,
                                use=tuple(parse_swaps(args.use, args.map)),
                                progress=None if quiet else progress_printer(),
                                should_interrupt=interrupt.reason)
    except RunInterruptedError as exc:
        print(f"upset run: {exc}", file=sys.stderr)
        return interrupt.exit_code
    if info.get("trim") and not quiet:
        print("trim    " + ", ".join(f"{k} {v}" for k, v in info["trim"].items()))
    print(f"log     {log_path}  ({info['steps']} steps in {info['wall_time']:.1f} s)")
    if info.get("initialization_warning"):
        print(f"warning {info['initialization_warning']}", file=sys.stderr)
    for key in ("stopped", "terminated"):
        if info.get(key):
            print(f"{key:<7} {info[key]}")
    from upset.report_run import report_scenario_run  # matplotlib: loaded only when a run is reported

    return report_scenario_run(log_path, out, write_report=not args.no_report, summary=not quiet)


def _cmd_fly(args) -> int:
    """Fly a scenario in real time from the browser cockpit; report every flight's log."""
    from master.pacing import PacingReport
    from upset.fly.loop import FlyError, FlyOptions, FlySession  # the cockpit server: only for flying
    from upset.fly.packets import Origin, parse_address

    scenario = load_scenario(args.scenario)
    values = {} if args.variant is None else {"aero.variant": args.variant}
    values.update(parse_settings(args.set, "fly"))
    scenario = apply_values(scenario, values, args.seed, args.duration)
    try:
        flightgear = parse_address(args.flightgear, "--flightgear") if args.flightgear else None
        motion = parse_address(args.motion, "--motion") if args.motion else None
        options = FlyOptions(speed=args.speed, port=args.port, serve=not args.no_cockpit,
                             flightgear=flightgear, motion=motion,
                             origin=Origin.parse(args.origin) if args.origin else Origin(),
                             events_on_time=args.events_on_time, realtime_priority=args.rt_priority,
                             hold_at_end=not (args.no_cockpit or args.exit_at_end))
    except ValueError as exc:
        raise SystemExit(f"upset fly: {exc}") from exc
    out = Path(args.out) if args.out else OUT_ROOT / f"{scenario.name}_fly"
    try:
        session = FlySession(scenario, out, options).start()
    except (FlyError, OSError) as exc:      # no manual mode; the cockpit port taken
        raise SystemExit(f"upset fly: {exc}") from exc
    if session.trim:
        print("trim    " + ", ".join(f"{k} {v}" for k, v in session.trim.items()))
    if session.url:
        print(f"cockpit {session.url}  (open it in a browser: keyboard or gamepad)", flush=True)
    print(f"fly {scenario.name}: {scenario.duration:g} s at {scenario.step:g} s, "
          f"{args.speed:g}x real time", file=sys.stderr)
    previous = signal.signal(signal.SIGINT, _end_flight_on_interrupt(session))
    try:
        records = session.fly(progress=progress_printer())
    finally:
        signal.signal(signal.SIGINT, previous)
        session.close()
    from upset.report_run import report_scenario_run  # matplotlib: loaded only when a run is reported

    for record in records:
        print(f"flight {record.flight}: {record.log_path}  ({record.steps} steps, {record.ended})")
        print(f"  {PacingReport(**record.pacing).describe()}; {record.scheduling}")
        if record.takeovers:
            print(f"  human pilot took over at t = {', '.join(f'{t:.2f}' for t in record.takeovers)} s")
        if not args.no_report:
            report_scenario_run(record.log_path, record.log_path.parent, write_report=True)
    return 0


def _end_flight_on_interrupt(session):
    """A SIGINT handler: the first Ctrl-C ends the flight at the next step (its log complete), the
    second interrupts as usual."""
    def handler(signum, frame) -> None:
        if session.end_requested:
            raise KeyboardInterrupt
        print("\nending the flight (Ctrl-C again to interrupt)", file=sys.stderr)
        session.request_end()
    return handler


#: exit code of a run stopped by SIGINT or SIGTERM: 128 + the signal number, as a shell reports it
EXIT_INTERRUPTED = 128 + signal.SIGINT
EXIT_TERMINATED = 128 + signal.SIGTERM


class _InterruptFlag:
    """``with`` block in which the first SIGINT or SIGTERM asks the run to stop at its next step
    (the log is closed with status ``interrupted``) and a second SIGINT aborts with
    KeyboardInterrupt."""

    def __init__(self) -> None:
        self.signal: signal.Signals | None = None
        self._previous: dict[int, object] = {}

    def _handle(self, signum, _frame) -> None:
        if self.signal is not None:
            if signum == signal.SIGINT:
                raise KeyboardInterrupt
            return
        self.signal = signal.Signals(signum)
        print(f"\nupset run: {self.signal.name}; stopping at the next step (Ctrl-C again to abort)",
              file=sys.stderr)

    def reason(self) -> str | None:
        return f"interrupted ({self.signal.name})" if self.signal is not None else None

    @property
    def exit_code(self) -> int:
        return EXIT_TERMINATED if self.signal == signal.SIGTERM else EXIT_INTERRUPTED

    def __enter__(self) -> _InterruptFlag:
        for signum in (signal.SIGINT, signal.SIGTERM):
            self._previous[signum] = signal.signal(signum, self._handle)
        return self

    def __exit__(self, *_exc: object) -> None:
        for signum, previous in self._previous.items():
            signal.signal(signum, previous)


def parse_settings(items: list[str], command: str = "run") -> dict[str, object]:
    """``--set TARGET=VALUE`` items as campaign-style values (``{"aero.aero_asym": 1}``).

    VALUE is read as a TOML value (``1``, ``0.5``, ``true``, ``"enhanced"``), else as a plain
    string; a quantity string (``"2 s"``, ``"45 deg"``) is converted to SI as in scenario files.
    """
    values: dict[str, object] = {}
    for item in items:
        target, sep, text = item.partition("=")
        target, text = target.strip(), text.strip()
        if not sep or not target or not text:
            raise SystemExit(f"upset {command}: --set '{item}' is not TARGET=VALUE (e.g. aero.aero_asym=1)")
        try:
            value: object = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text
        try:
            values[target] = value_in_si(value, target)
        except ValueError as exc:
            raise SystemExit(f"upset {command}: --set '{item}': {exc}") from exc
    return values


def _cmd_replay(args) -> int:
    """Run one component alone over an earlier run's log (e.g. the MDA over a recorded flight)."""
    out = args.out or args.log.with_name(f"{args.log.stem}_replay_{args.component}.mcap")
    system = None
    if args.system is not None:
        system = read_ssp(args.system) if args.system.suffix == ".ssp" else read_ssd(args.system)
    try:
        result = replay(args.log, args.component, out, system=system,
                        use=tuple(parse_swaps(args.use, args.map)))
    except ReplayError as exc:
        if "'system' argument" in str(exc):
            raise ReplayError(str(exc).replace("the 'system' argument", "--system FILE.ssd")) from None
        raise
    print(f"log     {out}  ({result.steps} steps in {result.wall_time:.1f} s)")
    return 0


def _cmd_campaign(args) -> int:
    """Run or resume a campaign; exit code 2 when runs failed."""
    import json

    from upset.campaign import CampaignError, CampaignStateError, load_campaign, run_campaign  # pandas

    try:
        campaign = load_campaign(args.campaign)
        if args.dry_run:
            for plan in campaign.plan():
                print(f"{plan.run_id}  seed={plan.seed}  {json.dumps(plan.values)}")
            print(f"{campaign.run_count} runs")
            return 0
        from master.campaign.backends import tls_security

        security = tls_security(args.tls_ca, args.tls_cert, args.tls_key)
        result = run_campaign(campaign, args.out, workers=args.workers, cluster=args.cluster,
                              scheduler=args.scheduler, retry_failed=args.retry_failed,
                              restart=args.restart, reuse=args.reuse,
                              progress=not args.quiet and args.verbosity != QUIET, security=security)
    except (CampaignError, CampaignStateError, ScenarioError, ValueError) as exc:
        print(f"upset campaign: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("upset campaign: interrupted; the runs in progress are recorded as interrupted. Run the "
              "same command again to resume.", file=sys.stderr)
        return EXIT_INTERRUPTED
    ok = int((result.table["status"] == "ok").sum())
    recovered = int(result.table["recovered"].fillna(False).astype(bool).sum())
    print(f"{result.campaign.name}: {ok} ok, {result.failed} failed, {recovered} recovered "
          f"of {len(result.table)} runs ({len(result.executed)} run now)")
    print(f"table   {result.table_path}")
    for path in result.figures:
        print(f"figure  {path}")
    return 0 if result.failed == 0 else 2


def _cmd_sim(args) -> int:
    """Run any system (.ssd/.ssp) for a time with a fixed step, logging every output to MCAP."""
    system = apply_swaps(read_ssp(args.system) if args.system.suffix == ".ssp" else read_ssd(args.system),
                         parse_swaps(args.use, args.map))
    start, stop, step = _experiment(args, system)
    parameters: dict[str, dict[str, object]] = {}
    for target, value in parse_settings(args.set, "sim").items():
        component, _, variable = target.partition(".")
        parameters.setdefault(component, {})[variable] = value
    log_path = args.out or Path(f"{system.name or args.system.stem}.mcap")
    print(f"sim {args.system}: {start:g} to {stop:g} s at {step:g} s", file=sys.stderr)
    result = run_system(system, stop - start, step, parameters, log_path=Path(log_path),
                        metadata={"system_file": str(args.system)}, progress=progress_printer(),
                        start_time=start)
    print(f"log     {log_path}  ({result.steps} steps in {result.wall_time:.1f} s)")
    if result.initialization is not None and result.initialization.warning():
        print(f"warning {result.initialization.warning()}", file=sys.stderr)
    for ended in (result.stopped, result.terminated):
        if ended:
            print(f"ended   {ended}")
    return 0


def _experiment(args, system) -> tuple[float, float, float]:
    """Start, stop and step [s] from the options, else start and stop from the system's
    ``ssd:DefaultExperiment``."""
    start = args.start if args.start is not None else system.start_time
    stop = args.stop if args.stop is not None else system.stop_time
    if stop is None:
        raise SystemExit(f"upset sim: {args.system} has no DefaultExperiment stopTime; give --stop SECONDS")
    if args.step is None:
        raise SystemExit("upset sim: give --step SECONDS (the communication step)")
    if not args.step > 0 or not stop > start:
        raise SystemExit(f"upset sim: need --step > 0 and a stop after the start (got step {args.step}, "
                         f"start {start}, stop {stop})")
    return float(start), float(stop), float(args.step)


def add_campaign_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``upset campaign``."""
    parser.add_argument("campaign", type=Path, help="campaign file (TOML)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N",
                       help="local process pool of N workers (default: one per core; 0 = in this process)")
    where.add_argument("--cluster", metavar="local:N", help="start a Dask LocalCluster of N worker processes")
    where.add_argument("--scheduler", metavar="ADDRESS", help="join a running Dask scheduler")
    parser.add_argument("--tls-ca", metavar="FILE", help="TLS: the CA certificate of the Dask scheduler")
    parser.add_argument("--tls-cert", metavar="FILE", help="TLS: this client's certificate")
    parser.add_argument("--tls-key", metavar="FILE", help="TLS: this client's private key")
    parser.add_argument("--out", type=Path, help="output folder (default out/campaigns/<name>)")
    parser.add_argument("--retry-failed", action="store_true", help="run the failed runs again")
    parser.add_argument("--restart", action="store_true", help="discard earlier results in the folder")
    parser.add_argument("--reuse", choices=["reset", "reinstantiate"], default="reset",
                        help="keep each worker's FMU instances between runs (fmi2Reset, default) or not")
    parser.add_argument("--dry-run", action="store_true", help="print the planned runs and stop")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def _cmd_report(args) -> int:
    from analysis.report import report_main  # matplotlib: loaded only for reports

    return report_main(args.report_args)


def _swap_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--use", action="append", default=[], metavar="UNIT=FMU",
                   help="replace a component's FMU (repeatable)")
    p.add_argument("--map", action="append", default=[], metavar="FILE",
                   help="TOML variable-name map old -> new for the replaced FMU")


def _cmd_linearize(args) -> int:
    """Trim, linearise through the FMUs and print the modes table (or all of it as JSON)."""
    from upset.api import linearize  # scipy and the modes package: loaded only for this command
    from upset.modes.conditions import ConditionError
    from upset.modes.identify import ModeError
    from upset.modes.linearize import LinearizationError

    target = args.target if args.target.startswith("FC") else Path(args.target)
    try:
        analysis = linearize(target, variant=args.variant, step=args.step,
                             use=tuple(parse_swaps(args.use, args.map)))
    except (ConditionError, ModeError, LinearizationError) as exc:
        print(f"upset linearize: {exc}", file=sys.stderr)
        return 1
    print(json.dumps(analysis.as_dict(), indent=2) if args.json else analysis.as_text())
    return 0


def make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="upset", description=__doc__.split("\n\n")[0])
    parser.add_argument("--version", action="version", version=f"upset {package_version()}")
    loudness = parser.add_mutually_exclusive_group()
    loudness.add_argument("-q", "--quiet", dest="verbosity", action="store_const", const=QUIET,
                          help="no progress line and no summary: only the files written and errors")
    loudness.add_argument("-v", "--verbose", dest="verbosity", action="store_const", const=VERBOSE,
                          help="also print the traceback of an error")
    parser.set_defaults(verbosity=NORMAL)
    parser.add_argument("--engine", choices=ENGINES, default=None,
                        help="how the FMUs run: in_process (the default) calls pythonfmu FMUs' Python "
                             "directly, fmi calls every FMU through its FMI binary; the same logs either "
                             f"way (sets ${ENGINE_ENV} for this command and its workers)")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("build", help="build every unit FMU (only what changed) and the default .ssp")
    p.add_argument("--force", action="store_true", help="rebuild even when sources are unchanged")
    p.add_argument("--only", action="append", metavar="UNIT", help="build only this unit (repeatable)")
    p.set_defaults(func=_cmd_build)
    p = sub.add_parser("system", help="system files: 'write' generates default.ssd from its TOML")
    p.add_argument("action", choices=["write"])
    p.add_argument("--toml", type=Path)
    p.add_argument("--ssd", type=Path)
    p.set_defaults(func=_cmd_system)
    p = sub.add_parser("check", help="check a system against its FMUs")
    p.add_argument("system", type=Path)
    p.add_argument("--strict-inputs", action="store_true",
                   help="an input left unconnected is an error, not a warning")
    _swap_arguments(p)
    p.set_defaults(func=_cmd_check)
    p = sub.add_parser("run", help="trim and fly a scenario: MCAP log, figures, report, summary")
    p.add_argument("scenario", type=Path)
    p.add_argument("--variant", choices=aero_variants(),
                   help="aerodynamic model variant (aero.variant; the aero unit's VARIANTS)")
    p.add_argument("--seed", type=int, help="override the scenario's seed")
    p.add_argument("--duration", type=float, metavar="SECONDS", help="override the scenario's duration")
    p.add_argument("--out", type=Path, help="output folder (default out/<scenario>)")
    p.add_argument("--no-trim", action="store_true", help="start from the [initial] values untrimmed")
    p.add_argument("--no-report", action="store_true", help="log and summary only (no figures)")
    p.add_argument("--set", action="append", default=[], metavar="TARGET=VALUE",
                   help="set a unit parameter, initial or recovery value as a campaign does, e.g. "
                   "--set aero.aero_asym=1 --set 'pilot.reaction_delay=2 s' (repeatable)")
    _swap_arguments(p)
    p.set_defaults(func=_cmd_run)
    p = sub.add_parser("fly", help="fly a scenario in real time: browser cockpit, human pilot, "
                       "hardware outputs")
    p.add_argument("scenario", type=Path)
    p.add_argument("--variant", help="aerodynamic model variant (aero.variant)")
    p.add_argument("--seed", type=int, help="override the scenario's seed")
    p.add_argument("--duration", type=float, metavar="SECONDS", help="override the scenario's duration")
    p.add_argument("--set", action="append", default=[], metavar="TARGET=VALUE",
                   help="set a unit parameter, initial or recovery value (as upset run)")
    p.add_argument("--port", type=int, default=8747, help="cockpit port on 127.0.0.1 (default 8747; 0: any)")
    p.add_argument("--speed", type=float, default=1.0, help="simulated seconds per wall second (default 1)")
    p.add_argument("--no-cockpit", action="store_true", help="no cockpit server (pacing and outputs only)")
    p.add_argument("--rt-priority", type=int, default=0, metavar="N",
                   help="fly under the real-time scheduler, SCHED_FIFO priority N (1..99; root or "
                   "CAP_SYS_NICE): keeps pace on a loaded machine (default 0: normal scheduling)")
    p.add_argument("--flightgear", metavar="HOST:PORT",
                   help="send FlightGear native-fdm (FGNetFDM v24) UDP packets there (off by default)")
    p.add_argument("--motion", metavar="HOST:PORT",
                   help="send the motion platform's pose and actuator lengths there (UDP, off by default)")
    p.add_argument("--origin", metavar="LAT,LON[,ELEV]",
                   help="where the flat earth's origin is on the globe for FlightGear (deg, deg, m)")
    p.add_argument("--events-on-time", action="store_true",
                   help="the scenario's events also fire at their own times (default: on their trigger only)")
    p.add_argument("--exit-at-end", action="store_true",
                   help="end when a flight ends by itself (default: the cockpit offers restart or end)")
    p.add_argument("--out", type=Path, help="output folder (default out/<scenario>_fly)")
    p.add_argument("--no-report", action="store_true", help="logs only (no figures)")
    p.set_defaults(func=_cmd_fly)
    p = sub.add_parser("replay", help="run one component alone over an earlier run's log")
    p.add_argument("log", type=Path, help="the run log (.mcap) whose recorded signals drive the unit")
    p.add_argument("--component", required=True, help="the component to replay (e.g. mda)")
    p.add_argument("--out", type=Path, help="output log (default <log>_replay_<component>.mcap)")
    p.add_argument("--system", type=Path, metavar="FILE.ssd",
                   help="the system the run flew (default: the log's 'system_file' metadata)")
    _swap_arguments(p)
    p.set_defaults(func=_cmd_replay)
    p = sub.add_parser("sim", help="run any system (.ssd/.ssp) for a time, logging every output")
    p.add_argument("system", type=Path)
    p.add_argument("--stop", type=float, metavar="SECONDS",
                   help="stop time (default: the DefaultExperiment's)")
    p.add_argument("--step", type=float, metavar="SECONDS", help="communication step")
    p.add_argument("--start", type=float, metavar="SECONDS",
                   help="start time (default: the DefaultExperiment's, else 0)")
    p.add_argument("--set", action="append", default=[], metavar="COMPONENT.VARIABLE=VALUE",
                   help="set a parameter or start value (repeatable)")
    p.add_argument("--out", type=Path, help="the MCAP log (default <system name>.mcap)")
    _swap_arguments(p)
    p.set_defaults(func=_cmd_sim)
    p = sub.add_parser("campaign", help="run or resume a campaign (sweeps, Monte Carlo)")
    add_campaign_arguments(p)
    p.set_defaults(func=_cmd_campaign)
    p = sub.add_parser("report", help="HTML report of a run log or campaign folder; CSV/Parquet export",
                       add_help=False, prefix_chars="\0")
    p.add_argument("report_args", nargs="*", help="arguments of 'upset report' (see 'upset report -h')")
    p.set_defaults(func=_cmd_report)
    p = sub.add_parser("linearize", help="trim, state-space A and B through the FMUs, and the modes "
                       "(short period, phugoid, Dutch roll, roll, spiral)")
    p.add_argument("target", help="a scenario file (its [initial] trim) or a CR-2144 flight condition "
                   "of b747_facts.json (FC1, FC2, FC5, ...)")
    p.add_argument("--variant", choices=aero_variants(), help="aerodynamic model variant (aero.variant)")
    p.add_argument("--step", type=float, metavar="SECONDS",
                   help="communication step of the one-step derivatives (default: the scenario's, 0.01 s "
                   "for a condition)")
    p.add_argument("--json", action="store_true", help="machine output: trim, A, B, modes as JSON")
    _swap_arguments(p)
    p.set_defaults(func=_cmd_linearize)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``upset`` command."""
    args = make_parser().parse_args(argv)
    if args.engine is not None:
        os.environ[ENGINE_ENV] = args.engine
    expected: tuple[type[BaseException], ...] = (SystemCheckError, InterfaceError, AlgebraicLoopError,
                                                 RunError, SetupError, SspError, ScenarioError,
                                                 BuildError, TrimError, CampaignTrimError, ReplayError,
                                                 RunFailedError, DiskFullError, ParameterUnitError,
                                                 LogError)
    try:
        return args.func(args)
    except expected as exc:
        if args.verbosity == VERBOSE:
            traceback.print_exc()
        print(f"upset {args.command}: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
