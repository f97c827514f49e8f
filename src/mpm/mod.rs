//! The explicit CPDI1 material point solver (sections 2, 2.2 and Table 3 of the seed paper).
