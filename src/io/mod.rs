//! Input and output: configs with units, atomic files, ParaView output, the HDF5 time series.
pub mod atomic;
pub mod cell;
pub mod checkpoint;
pub mod config;
pub mod ibamr;
pub mod regrid_log;
pub mod series;
pub mod units;
pub mod vtk;
