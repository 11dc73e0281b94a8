//! SAT solvers: external processes and the embedded default, behind one interface.
