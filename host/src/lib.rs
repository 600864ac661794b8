//! bodyschema host library.
