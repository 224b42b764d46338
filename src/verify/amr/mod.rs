//! `bolus verify amr`: the adaptive-mesh checks of docs/amr.md, "Verification".
pub mod es_two_level;
