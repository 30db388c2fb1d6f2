//! Arm statics (in progress).
