"""Independent checks of bridge_fem against other codes (optional dependencies).

* :mod:`bridge_fem.validation.opensees` — the same FEModel built in OpenSees (openseespy,
  imported only when a function needs it), its modes, the convention-matched copy of our
  model;
* :mod:`bridge_fem.validation.opensees_compare` — MAC pairing and the comparison table;
* :mod:`bridge_fem.validation.opensees_transient` — the same model's Newmark transient in
  OpenSees under given nodal loads (the moving-force benchmark,
  ``scenarios/benchmarks/opensees_moving_forces.py``);
* :mod:`bridge_fem.validation.examples` — the example models of the cross-check.

Importing this package needs numpy and scipy only; it never imports ``vbi_exudyn``.
"""
