"""Package data: the template spec that ``preload init`` writes (``spec.yaml``)."""
