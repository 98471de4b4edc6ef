//! The ProsthesisPlant FMU binary: the exports of the FMI 2.0 layer for the plant model.

legsim_fmi2::export_fmi2!(prosthesis_plant::Plant);
