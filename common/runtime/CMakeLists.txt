# usvt::runtime (see docs/architecture.md)
