"""The application layer: the ``quadgym`` command line (:mod:`quadgym.app.cli`) and the report
of a results store against the paper (:mod:`quadgym.app.report`). It sits on top of the core
(:mod:`quadgym`), the optimiser (:mod:`quadgym.optim`) and training (:mod:`quadgym.train`), and
nothing below imports it."""
