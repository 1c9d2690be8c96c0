# usvt::dds (see docs/architecture.md)
