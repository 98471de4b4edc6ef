//! Target `model_description`: every input must give `Ok` or `Err`, never a panic, an abort
//! or a hang.

/// `legsim_import::ModelDescription::parse` on arbitrary UTF-8.
pub fn model_description(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(md) = legsim_import::ModelDescription::parse(text) {
        // Exercise the accessors a master uses after parsing.
        let _ = md.co_simulation_identifier();
        for i in 0..md.variables.len().min(64) {
            let _ = md.direct_input_dependencies(i);
        }
        if let Some(v) = md.variables.first() {
            let _ = md.variable(&v.name);
            let _ = md.variable_index(&v.name);
        }
    }
}
