"""The learner: one episode (``rollout``), the workers that run many (``workers``, on Ray or in-process),
Augmented Random Search (``ars``), the settings pre-training and the curricula share (``training_settings``)
and pre-training itself (``pretrain``)."""
