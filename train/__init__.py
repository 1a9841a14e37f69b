"""Training (installed as ``quadgym.train``): PPO policies of the quadgym envs, above all the
footfall-pattern env, their warm starts of the optimiser, and comparisons with random
multistart.

To change ..., open:

- the PPO hyperparameters per env id (``hyperparams/ppo.yml``, in the RL Zoo's format) and
  their parsing: ``config.py``
- training (VecNormalize, checkpoints, gait evaluation, resume) and reloading a run: ``ppo.py``
- a policy's rollouts, cost of transport, speed and gait class over speeds: ``evaluate.py``
- trained agents of the per-step env (``quadgym train`` folders and RL Zoo runs) as the zoo
  reports them, with the optimality gap: ``baselines.py``
- learning curves of training runs from their evaluations.csv: ``curves.py``
- a policy folder laid out as an RL Zoo run (for ``rl_zoo3.enjoy``): ``zoo_export.py``
- warm starts: rollout -> steady stride -> footfall pattern -> optimiser guess, or a pattern
  policy's patterns -> built strides -> guesses: ``propose.py``
- a pattern policy cloned from a stored study's optima (demonstrations, regression):
  ``clone.py``
- rounds of a policy's proposals, their solves and a policy cloned from the training
  conditions' optima, over a family of morphologies, judged at held-out ones: ``loop.py``
- warm starts from the gait templates: template -> pattern -> built stride -> guess:
  ``templates.py``
- warm starts against random multistart (lowest J_tot, solves and time to it): ``compare.py``
- the same over a speed sweep, with continuation and the gait templates as baselines:
  ``sweep_comparison.py``; its table and figure: ``sweep_table.py``; a stored random study
  read as its random side: ``reference_study.py``
- the default search, a portfolio of every method at one condition: ``portfolio.py``
- the shipped policies, one folder per preset: ``policies/``
"""
