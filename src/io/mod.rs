//! Input and output: configs with units, atomic files, ParaView output.
pub mod atomic;
pub mod checkpoint;
pub mod config;
pub mod ibamr;
pub mod regrid_log;
pub mod units;
pub mod vtk;
