//! The neuromuscular subject's walks as a gait laboratory and an optimiser see them.
//!
//! [`walk`] runs one walk of [`neuromuscular_subject`]'s walker on the belt and samples it every
//! millisecond; [`gait`] measures it (events, strides, GRF humps, angles against Schwartz et
//! al. 2008 Slow); [`cost`] scores it; [`optimize`] searches the reflex gains with CMA-ES and
//! writes them with their provenance.

pub mod cost;
pub mod gait;
pub mod optimize;
pub mod response;
pub mod walk;
