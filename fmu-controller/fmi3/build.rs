//! Writes the model name and the instantiation token of the FMI 3.0 variant (fmi-export wants
//! them as constants) from the core's declaration: the token is the interface hash of the
//! interface GUID of the model core, so it follows every change of the declaration.

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    #[cfg(feature = "export")]
    {
        use impedance_controller::Controller as Core;
        let name = <Core as legsim_model::Model>::info().model_name;
        let token = legsim_model::guid::<Core>();
        let out =
            std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
        std::fs::write(
            out.join("fmi3_constants.rs"),
            format!(
                "/// modelName.\npub const MODEL_NAME: &str = {name:?};\n                 /// instantiationToken.\npub const INSTANTIATION_TOKEN: &str = {token:?};\n"
            ),
        )
        .expect("cannot write fmi3_constants.rs");
    }
}
