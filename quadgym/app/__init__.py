"""The application layer: the ``quadgym`` command line (:mod:`quadgym.app.cli`) and the report
of a results store against the paper (:mod:`quadgym.app.report`). It sits on top of the core
(:mod:`quadgym`), the optimiser (:mod:`quadgym.optim`) and training (:mod:`quadgym.train`), and
nothing below imports it.

To change ..., open:

- the ``quadgym`` entry point, its subcommands and exit statuses: ``cli.py``
- argument groups shared by the subcommands (problem, multistart, solver, output): ``arguments.py``
- the optimiser's subcommands (solve, sweep, report, render): ``optim_commands.py``
- the training subcommands (train, clone, loop, compare, evaluate): ``train_commands.py``
- a results store as a table of valid local optima, the paper's cases in it: ``store_table.py``
- reading a store from disk (records, run.json, sweep.json; what was missing): ``store_reader.py``
- the report's page, sections, tables and figures (Fig 3-10): ``report/``
"""
