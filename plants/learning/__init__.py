"""The learning half of the paper: Monte Carlo data, gain optimisation and the f_θ predictor.

Importing this package imports neither torch nor pymoo; only :mod:`.model`, :mod:`.train`
and :mod:`.examples` (torch) and :func:`.optimise.nsga2_front` (pymoo) do.  Entry points:

* :func:`plants.learning.config.load_config` — the versioned TOML configuration;
* :func:`plants.learning.dataset.build_transient_dataset`,
  :func:`plants.learning.science.build_science_dataset` — resumable, parallel datasets;
* :func:`plants.learning.train.train_transient_predictor`,
  :func:`plants.learning.train.write_predictor` — f_θ and its ``.npz`` / ``.onnx`` files;
* :func:`plants.learning.weights.load_npz` — the weights without torch
  (``load_npz(path).predict(x)`` is the float64 reference evaluation);
* :func:`plants.learning.examples.train_example` — a small trained example for tests;
* :func:`plants.learning.tables.paper_tables` — the paper's tables and figures.

See ``docs/learning.md``.
"""
