"""Monte Carlo campaigns: campaign files (:mod:`~autoland.campaign.config`), running them on
local workers or a Dask cluster (:mod:`~autoland.campaign.runner`), the Parquet result store
(:mod:`~autoland.campaign.store`) and the ``run``/``rerun``/``report`` commands
(:mod:`~autoland.campaign.cli`).
"""
