//! Every released interface of the controller, oldest first: the one place an interface
//! change is recorded. The declaration's `version` is the newest one's, and the test
//! `tools/legsim/tests/interface_versions.rs` fails until a changed interface is appended
//! here (it prints the line to append). Never edit a released line.

use legsim_model::Released;

/// The controller's releases, oldest first.
pub const RELEASES: &[Released] = &[
    Released {
        version: "0.1.0",
        guid: "{66d8fcf8-79a1-83a7-830c-3d051c3a9dcf}",
    },
    // eq_blend, phase_mode, thigh_angle and the thigh_* parameters.
    Released {
        version: "0.2.0",
        guid: "{a97c3740-8b54-88c2-b790-7a1e2f30de11}",
    },
    // Units on the coefficients (k[i] N.m/rad, d[i] N.m.s/rad) and on gamma (N.m/rad); no
    // variable added or moved.
    Released {
        version: "0.2.1",
        guid: "{7d7738ff-184a-8ed5-859b-250a3f0aa73e}",
    },
];
