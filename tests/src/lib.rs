//! Workspace-level scenario tests live in `tests/`; this library is intentionally empty.
