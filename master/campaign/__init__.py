"""Campaigns: many runs of one system (sweeps, Monte Carlo) on a local pool or Dask, resumable.

The engine (:func:`master.campaign.engine.run_campaign`) plans nothing itself: a campaign gives its
run plans, and a :class:`~master.campaign.engine.CampaignApp` says what one run does and what its
metrics are. Records are written atomically per run (:mod:`master.campaign.records`), so an
interrupted campaign resumes where it stopped; :mod:`master.campaign.backends` runs them in this
process, a local process pool or on Dask; :mod:`master.campaign.results` builds the table.
"""
