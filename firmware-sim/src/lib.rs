//! Emulated CAN joint modules.
