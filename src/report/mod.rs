//! The reports that reproduce the dissertation's figures and tables: each
//! writes PNG figures and a markdown page with the numbers into a folder.

pub mod chapter3;
pub mod chapter6;
pub mod continuum;
pub mod extremes;
pub mod tradeoff;
