//! The `Faulty` test model as an FMI 2.0 Co-Simulation binary.

legsim_fmi2::export_fmi2!(legsim_test_models::Faulty);
