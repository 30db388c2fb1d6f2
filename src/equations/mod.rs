//! The paper's equations (1)–(6) (in progress).
