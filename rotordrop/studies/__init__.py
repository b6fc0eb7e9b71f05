"""The studies: many drops on the shared case engine (:func:`~rotordrop.studies.sweeps.case_runner`,
every local core or a Dask cluster, resumable). :mod:`~rotordrop.studies.sweeps` grids,
thresholds and regime maps; :mod:`~rotordrop.studies.uncertainty` probabilities over random
drops; :mod:`~rotordrop.studies.recontrol_maps` the recontrol maps;
:mod:`~rotordrop.studies.fidelity` the search for a single slip in Table 1.
"""
