//! Plans: agents' paths over time, their costs, and the file formats they travel in.
