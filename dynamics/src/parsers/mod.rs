//! Model parsers (Pinocchio's `parsers/`).

pub mod urdf;
