# Unit tests for services/tools/viz.
