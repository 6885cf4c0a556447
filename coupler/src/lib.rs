//! hotpress-coupler: a generic FMI 2.0 / 3.0 co-simulation importer and
//! master algorithms. It never depends on the hotpress solver crate.
