"""The policy shipped with the package: ``iceship evaluate --agent pretrained``.

``model.zip`` (SB3), ``vecnormalize.json`` (its observation statistics), ``config.json``
(its training run's configuration) and ``README.md`` (what it is and how it scores), written
by :func:`agents.train.export_policy`.
"""
