//! The descriptions of both versions read through the public API: FMI 2.0 and FMI 3.0 text
//! into the one `ModelDescription`, and what a file declares as written (`Declared`).

mod fmi2 {
    use legsim_import::ModelDescription;

    const TWO_NAMED_X: &str = r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="input"><Real start="0"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;

    #[test]
    fn two_variables_of_one_name_are_refused_by_name() {
        let e = ModelDescription::parse(TWO_NAMED_X)
            .unwrap_err()
            .to_string();
        assert!(e.contains("two variables are named \"x\""), "{e}");
        let fmi3 = TWO_NAMED_X
            .replace(
                "fmiVersion=\"2.0\"",
                "fmiVersion=\"3.0\" instantiationToken=\"g\"",
            )
            .replace("<ScalarVariable", "<Float64")
            .replace("</ScalarVariable>", "</Float64>")
            .replace("<Real/>", "")
            .replace("<Real start=\"0\"/>", "");
        let e = ModelDescription::parse_fmi3(&fmi3).unwrap_err().to_string();
        assert!(e.contains("two variables are named \"x\""), "{e}");
    }
}

mod fmi3 {
    use legsim_import::{Dimension, ModelDescription, ScalarType};
    use legsim_model::Causality;

    /// A description in the Reference FMUs' form, `variables` its ModelVariables.
    fn md(variables: &str) -> String {
        format!(
            r#"<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{{t}}">
  <CoSimulation modelIdentifier="M"/>
  <ModelVariables>{variables}</ModelVariables>
</fmiModelDescription>"#
        )
    }

    #[test]
    fn every_type_of_the_standard_is_read_with_its_start() {
        let types = [
            ("Float32", ScalarType::Float32),
            ("Float64", ScalarType::Real),
            ("Int8", ScalarType::Int8),
            ("UInt8", ScalarType::UInt8),
            ("Int16", ScalarType::Int16),
            ("UInt16", ScalarType::UInt16),
            ("Int32", ScalarType::Integer),
            ("UInt32", ScalarType::UInt32),
            ("Int64", ScalarType::Int64),
            ("UInt64", ScalarType::UInt64),
            ("Boolean", ScalarType::Boolean),
            ("Enumeration", ScalarType::Enumeration),
        ];
        let mut xml: String = types
            .iter()
            .enumerate()
            .map(|(vr, (t, _))| {
                format!(r#"<{t} name="{t}_in" valueReference="{vr}" causality="input" start="1"/>"#)
            })
            .collect();
        xml.push_str(
            r#"<String name="s" valueReference="20" causality="input"><Start value="a b"/></String>
            <Binary name="b" valueReference="21" causality="output"><Start value="666f6f"/></Binary>"#,
        );
        let d = ModelDescription::parse_fmi3(&md(&xml)).unwrap();
        for ((t, ty), v) in types.iter().zip(&d.variables) {
            assert_eq!((v.name.as_str(), v.scalar_type), (&*format!("{t}_in"), *ty));
            assert_eq!(v.start.as_deref(), Some("1"));
            assert!(v.dimensions.is_empty() && v.clocks.is_empty() && !v.structural);
            assert_eq!(v.scalar_type.element_name("3.0"), *t);
        }
        let (s, b) = (&d.variables[12], &d.variables[13]);
        assert_eq!(
            (s.scalar_type, s.start.as_deref()),
            (ScalarType::String, Some("a b"))
        );
        assert_eq!(
            (b.scalar_type, b.start.as_deref()),
            (ScalarType::Binary, Some("666f6f"))
        );
        assert!(d.clocked_variables().is_empty());
    }

    #[test]
    fn arrays_have_fixed_and_structural_dimensions() {
        let d = ModelDescription::parse_fmi3(&md(r#"
            <UInt64 name="n" valueReference="1" causality="structuralParameter" variability="fixed" start="3"/>
            <Float64 name="A" valueReference="2" causality="parameter" variability="fixed" start="1 2 3 4 5 6">
              <Dimension start="2"/><Dimension valueReference="1"/>
            </Float64>
            <String name="names" valueReference="3" causality="parameter" variability="fixed">
              <Dimension start="2"/><Start value="x"/><Start value="y"/>
            </String>
            <Float64 name="bad" valueReference="4" causality="output">
              <Dimension valueReference="2"/>
            </Float64>"#))
        .unwrap();
        let n = &d.variables[0];
        assert!(n.structural && n.causality == Causality::Parameter);
        let a = &d.variables[1];
        assert_eq!(a.dimensions, [Dimension::Fixed(2), Dimension::Parameter(1)]);
        assert_eq!(d.shape(a).unwrap(), [2, 3]);
        assert_eq!(d.shape(n).unwrap(), Vec::<usize>::new());
        assert_eq!(d.variables[2].start.as_deref(), Some("x y"));
        // A size that is no whole number (A's start is a list) is an error naming both.
        let why = d.shape(&d.variables[3]).unwrap_err().to_string();
        assert!(
            why.contains("\"bad\", Dimension 1") && why.contains("A"),
            "{why}"
        );
    }

    #[test]
    fn a_dimension_needs_one_size_and_clocks_are_named() {
        let both = md(
            r#"<Float64 name="x" valueReference="1"><Dimension start="2" valueReference="3"/></Float64>"#,
        );
        let why = format!("{:#}", ModelDescription::parse_fmi3(&both).unwrap_err());
        assert!(
            why.contains("\"x\"") && why.contains("exactly one"),
            "{why}"
        );
        let d = ModelDescription::parse_fmi3(&md(r#"
            <Clock name="tick" valueReference="1" causality="input" intervalVariability="constant"/>
            <Int32 name="count" valueReference="2" causality="output" clocks="1"/>
            <Int32 name="free" valueReference="3" causality="output"/>"#))
        .unwrap();
        assert_eq!(d.variables[0].scalar_type, ScalarType::Clock);
        assert_eq!(d.variables[1].clocks, [1]);
        assert_eq!(d.clocked_variables(), ["tick", "count"]);
    }
}

mod declared {
    use legsim_import::{Declared, ModelDescription};

    const MD: &str = r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{g}"
    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" version="2" author="a &amp; b"
    numberOfEventIndicators="3">
  <ModelExchange modelIdentifier="ME" completedIntegratorStepNotNeeded="true"/>
  <CoSimulation modelIdentifier="CS" canHandleVariableCommunicationStepSize="1"
      xsi:foo="bar"><SourceFiles><File name="m.c"/></SourceFiles></CoSimulation>
  <UnitDefinitions><Unit name="m"><BaseUnit m="1"/></Unit><Unit name="s"/></UnitDefinitions>
  <LogCategories><Category name="logAll"/></LogCategories>
  <DefaultExperiment stopTime="3.0" startTime="0.0"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" initial="exact"><Real start="1" min="0" max="2"/></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="1"><Real derivative="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Derivatives><Unknown index="2"/></Derivatives></ModelStructure>
</fmiModelDescription>"#;

    fn pairs(list: &[(&str, &str)]) -> Vec<(String, String)> {
        list.iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    }

    #[test]
    fn attributes_are_kept_as_written_in_document_order() {
        let md = ModelDescription::parse(MD).unwrap();
        let d = &md.declared;
        assert_eq!(
            (d.version.as_deref(), d.author.as_deref()),
            (Some("2"), Some("a & b"))
        );
        assert_eq!(d.number_of_event_indicators.as_deref(), Some("3"));
        let cs = [
            ("modelIdentifier", "CS"),
            ("canHandleVariableCommunicationStepSize", "1"),
            ("foo", "bar"),
        ];
        assert_eq!(d.co_simulation, Some(pairs(&cs)));
        let me = [
            ("modelIdentifier", "ME"),
            ("completedIntegratorStepNotNeeded", "true"),
        ];
        assert_eq!(d.model_exchange, Some(pairs(&me)));
        let experiment = [("stopTime", "3.0"), ("startTime", "0.0")];
        assert_eq!(d.default_experiment, pairs(&experiment));
        assert_eq!(
            (d.units.clone(), d.log_categories.clone()),
            (vec!["m".into(), "s".into()], vec!["logAll".into()])
        );
        assert_eq!(d.continuous_states, 1);
        let x = &md.variables[0];
        assert_eq!(
            (x.initial.as_deref(), x.min.as_deref(), x.max.as_deref()),
            (Some("exact"), Some("0"), Some("2"))
        );
        // The master's view is unchanged: the typed capabilities are still read.
        assert!(
            md.co_simulation
                .unwrap()
                .can_handle_variable_communication_step_size
        );
    }

    #[test]
    fn base_units_are_read_with_their_defaults_and_a_bad_one_is_unknown() {
        let md = ModelDescription::parse(&MD.replace(
            r#"<Unit name="s"/>"#,
            r#"<Unit name="s"/><Unit name="degC"><BaseUnit K="1" offset="273.15"/></Unit>
            <Unit name="deg/s"><BaseUnit s="-1" rad="1" factor="0.017453292519943295"/></Unit>
            <Unit name="odd"><BaseUnit m="half"/></Unit>"#,
        ))
        .unwrap();
        let units = &md.declared.unit_definitions;
        let base = |name: &str| units.iter().find(|u| u.name == name).unwrap().base;
        let m = base("m").unwrap();
        assert_eq!(
            (m.exponents, m.factor, m.offset),
            ([0, 1, 0, 0, 0, 0, 0, 0], 1.0, 0.0)
        );
        assert_eq!(base("s"), None);
        let celsius = base("degC").unwrap();
        assert_eq!(
            (celsius.quantity(), celsius.offset),
            ("K".to_owned(), 273.15)
        );
        let rate = base("deg/s").unwrap();
        assert_eq!(rate.quantity(), "s-1.rad");
        assert_eq!(rate.factor, 0.017453292519943295);
        assert_eq!(base("odd"), None);
        assert_eq!(md.declared.units.len(), 5);
    }

    #[test]
    fn a_description_without_the_optional_parts_declares_nothing() {
        let md = ModelDescription::parse(
            r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g"><ModelVariables/></fmiModelDescription>"#,
        )
        .unwrap();
        assert_eq!(md.declared, Declared::default());
    }
}
