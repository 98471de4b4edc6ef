//! The ImpedanceController FMU binary: the exports of the FMI 2.0 layer for the controller model.

legsim_fmi2::export_fmi2!(impedance_controller::Controller);
