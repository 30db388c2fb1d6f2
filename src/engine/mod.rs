//! The upper agent of QDSEGA (in progress).
