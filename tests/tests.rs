//! Integration tests: one binary, one module per area.

// util: fixtures, solvers on PATH, running the binaries.
mod util;
// faults: a fake solver failing in every way, and SIGINT, SIGTERM and SIGHUP.
mod faults;
// help: every binary's --help, snapshotted.
mod help;
// reference: an exhaustive joint-state MAPF solver sharing no code with the library.
mod reference;
// bad_input: one fixture per input defect, messages snapshotted; huge flag values, a BOM.
mod bad_input;
// drive: mapf-drive end to end and the Unix pipeline with real solvers.
mod drive;
// encode: snapshots and semantic checks of the formulas.
mod encode;
// export: mapf-drive --export, the files, the manifest (shared folders too), the GBD hash, SIGINT.
mod export;
// certify: mapf-drive --certify with real solvers and checkers, tampered proofs.
mod certify;
// engine: the default search engine against the reference, technique by technique.
mod engine;
// encodings: truth tables of every at-most-one and cardinality encoding.
mod encodings;
// solver: presets against real solver processes.
mod solver;
// fuzz: every parser on mutated fixtures, bounded; no panic, no hang, errors name the file.
mod fuzz;
// validate: mapf-validate on good, bad and peer-format plans, with and without -k.
mod validate;
// formats: every plan format mapf-drive and mapf-decode write, read back into the same paths.
mod formats;
// render: mapf-render's pictures by their pixels (resvg) and in a real browser (Chromium).
mod render;
// batch: mapf-batch with the real mapf-drive: resume, locks, faults, shards, parallel, Slurm, merge.
mod batch;
// frontier: limits that keep the best plan, --anytime, first plans, quick unsolvable proofs.
mod frontier;
// lacam: the constructive planner against the validator and the reference.
mod lacam;
// outputs: output files: never an input, umask and modes, symlinks, both or none, no temp file left.
mod outputs;
// exit_codes: the exit-code table, each binary and each code a short run can show.
mod exit_codes;
