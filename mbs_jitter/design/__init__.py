"""The co-design of the drive: the cheapest SADM, gearbox and mirror that meet the pointing requirement.

Modules
-------
drive    the drive's electrical power and its torque margin (ECSS-E-ST-33-01C) in closed form
screen   one evaluation: a design's robust frequency-domain screen over the ``[uncertainty]`` box
search   the multi-objective search (optuna's NSGA-II) on the parallel engine, resumed from its store
verify   the candidates in the time domain: the budget and a robust campaign
study    the whole co-design: search, front, verification, recommendation, sensitivity
plots    the trade-space figure
report   the written files: the recommended scenario, the front, the figure, ``design.json``

See the package README for the choices and the measured figures.
"""
