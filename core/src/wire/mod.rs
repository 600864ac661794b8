//! CAN protocol (to be written).
