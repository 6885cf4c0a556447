//! hotpress-fmu: FMI 2.0 / 3.0 co-simulation export.
