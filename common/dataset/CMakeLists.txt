# usvt::dataset (see docs/architecture.md)
