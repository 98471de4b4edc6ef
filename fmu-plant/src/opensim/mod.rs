//! The plant as an OpenSim model (OpenSim 4): its segments, masses, inertias, joints and contact
//! points in an `.osim` document, the coordinates of a run as OpenSim names and units them, and
//! the ground reaction as external loads on the feet.
//!
//! - [`limb`]: the prosthetic limb below the hip the plant moves (`subject` 0 and 1); its items
//!   are re-exported here.
//! - [`whole_body`]: the neuromuscular amputee (`subject = 2`), both legs and the trunk.
//! - `xml`: the documents both are written as.

pub mod limb;
pub mod whole_body;
mod xml;

pub use limb::{
    COORDINATES, ROTATIONAL, coordinates, external_loads_xml, ground_reaction,
    ground_reaction_labels, model_xml,
};
