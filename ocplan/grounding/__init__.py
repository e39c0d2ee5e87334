"""Symbol grounding: scene -> predicate truth values (Agostini and Lee, section
"State abstraction using probability density functions"; how it works:
docs/grounding.md).

Modules (numpy, scipy and pybullet are imported only by these, never by
``import ocplan`` or the planning path):

* ``online_gmm``  OnlineGMM: incremental EM with Gaussian generation
* ``kde``         KDEModel: the Gaussian KDE baseline (Dearden and Burbridge)
* ``predicate``   PredicateModel: G+ / G- pair, P+ (density estimate), confidence, decision
* ``features``    9-D physical states and normalised pair differences
* ``grounder``    SymbolGrounder: the teacher loop; save_models / load_models
* ``relations``   the object-centered vocabulary (faces, air, hand)
* ``scenes``      random PyBullet scenes (the paper's, stacking), settled, with contacts
* ``oracle``      GeometricOracle: the teacher answering from contacts
* ``experiment``  run_grounding_experiment: the paper's online and batch experiments
* ``train``       train_grounding: models for ``ocplan ground``
* ``ground``      run_ground: scene file + models -> oc planning problem
* ``commands``    the click commands (experiment grounding, train-grounding, ground)
"""
