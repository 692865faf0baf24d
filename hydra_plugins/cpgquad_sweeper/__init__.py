"""``hydra/sweeper=cpgquad_optuna``: an optimising Hydra sweeper on Optuna's ask/tell API.

Hydra's own ``hydra-optuna-sweeper`` (1.3.0, the newest release) requires ``optuna<3`` and
cannot be installed beside the Optuna >= 4 cpgquad uses; the Nevergrad sweeper (1.2.0) would
pull numpy 1.19 and bayesian-optimization 1.x. This one is small and speaks the same language:

    cpgquad-gaits -m hydra/sweeper=cpgquad_optuna hydra.sweeper.n_trials=20 \\
        'cpg.X=interval(-0.05,0.05)' 'gait=choice(trot,pace)'

Sweep parameters come from the command line or ``hydra.sweeper.params`` in Hydra's sweep
syntax: ``interval(a,b)`` (float; tags ``int`` for whole numbers, ``log`` for a log scale),
``choice(...)`` and ``range(...)``. Every job must return a number (the cpgquad apps return
their objective); the study maximises it unless ``direction=minimize``.
"""
