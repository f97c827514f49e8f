//! The SHPB model: case file, specimen between two rigid planes, forces f_i, f_t, f_a.
