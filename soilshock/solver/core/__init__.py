"""The core shared by every solver (1D and 2D Godunov, the 1D cross scheme).

* :mod:`.status`     -- the status codes a step kernel returns, their messages, the error they raise;
* :mod:`.predictor`  -- the predictors (decay solvers) by name and code, and the choice of the
  acoustic decay at a face;
* :mod:`.cellstate`  -- a cell's equation-of-state quantities (p, a, separation) and its state after
  the corrector (mass, volume and memory to density, pressure, speed);
* :mod:`.plasticity` -- the deviator's return to the yield surface, (1.2);
* :mod:`.boundaries` -- the boundary kinds and the boundary of a domain end or side;
* :mod:`.steploop`   -- the time loop (landing on stop times, a collapsing step);
* :mod:`.fields`     -- the declared fields of a simulation: what a checkpoint stores.
* :mod:`.exactsum`   -- sums of float64 values that are exact, then rounded once (the same in any order).

Nothing here imports a solver; every solver imports from here.
"""
