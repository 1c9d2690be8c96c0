# usvt::geometry (see docs/architecture.md)
