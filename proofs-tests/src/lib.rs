//! Shared strategies and helpers for the property tests.
