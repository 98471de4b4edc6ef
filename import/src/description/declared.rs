//! [`Declared`]: what a `modelDescription.xml` declares beyond what a master uses, read as
//! written in a second pass over the text. The elements and attributes read here have the same
//! names in FMI 2.0 and FMI 3.0, so one reader serves both versions.

use std::fmt;

use serde::Deserialize;
use serde::de::{Deserializer, IgnoredAny, MapAccess, Visitor};

use super::{BaseUnit, Declared, UnitDefinition};

#[derive(Deserialize)]
struct RawDeclared {
    #[serde(rename = "@version")]
    version: Option<String>,
    #[serde(rename = "@author")]
    author: Option<String>,
    #[serde(rename = "@copyright")]
    copyright: Option<String>,
    #[serde(rename = "@license")]
    license: Option<String>,
    #[serde(rename = "@generationDateAndTime")]
    generation_date_and_time: Option<String>,
    #[serde(rename = "@variableNamingConvention")]
    variable_naming_convention: Option<String>,
    #[serde(rename = "@numberOfEventIndicators")]
    number_of_event_indicators: Option<String>,
    #[serde(rename = "CoSimulation")]
    co_simulation: Option<Attributes>,
    #[serde(rename = "ModelExchange")]
    model_exchange: Option<Attributes>,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: Option<Attributes>,
    #[serde(rename = "UnitDefinitions")]
    unit_definitions: Option<RawUnits>,
    #[serde(rename = "LogCategories")]
    log_categories: Option<RawCategories>,
    #[serde(rename = "ModelStructure")]
    model_structure: Option<RawStructure>,
}

#[derive(Deserialize)]
struct Named {
    #[serde(rename = "@name")]
    name: Option<String>,
}

#[derive(Deserialize)]
struct RawUnits {
    #[serde(rename = "Unit", default)]
    units: Vec<RawUnit>,
}

#[derive(Deserialize)]
struct RawUnit {
    #[serde(rename = "@name")]
    name: Option<String>,
    #[serde(rename = "BaseUnit")]
    base: Option<RawBaseUnit>,
}

/// `<BaseUnit>`'s attributes as written: the exponents (`kg` ... `rad`), `factor`, `offset`.
#[derive(Deserialize)]
struct RawBaseUnit {
    #[serde(rename = "@kg")]
    kg: Option<String>,
    #[serde(rename = "@m")]
    m: Option<String>,
    #[serde(rename = "@s")]
    s: Option<String>,
    #[serde(rename = "@A")]
    a: Option<String>,
    #[serde(rename = "@K")]
    k: Option<String>,
    #[serde(rename = "@mol")]
    mol: Option<String>,
    #[serde(rename = "@cd")]
    cd: Option<String>,
    #[serde(rename = "@rad")]
    rad: Option<String>,
    #[serde(rename = "@factor")]
    factor: Option<String>,
    #[serde(rename = "@offset")]
    offset: Option<String>,
}

impl RawBaseUnit {
    /// The base unit, `None` if an attribute is not a number of its kind (such a unit converts
    /// nothing rather than failing the whole description).
    fn parse(self) -> Option<BaseUnit> {
        let exponent = |text: Option<String>| match text {
            None => Some(0),
            Some(t) => t.trim().parse::<i32>().ok(),
        };
        let number = |text: Option<String>, default: f64| match text {
            None => Some(default),
            Some(t) => t.trim().parse::<f64>().ok().filter(|v| v.is_finite()),
        };
        let exponents = [
            exponent(self.kg)?,
            exponent(self.m)?,
            exponent(self.s)?,
            exponent(self.a)?,
            exponent(self.k)?,
            exponent(self.mol)?,
            exponent(self.cd)?,
            exponent(self.rad)?,
        ];
        let factor = number(self.factor, 1.0).filter(|f| *f != 0.0)?;
        let offset = number(self.offset, 0.0)?;
        Some(BaseUnit {
            exponents,
            factor,
            offset,
        })
    }
}

#[derive(Deserialize)]
struct RawCategories {
    #[serde(rename = "Category", default)]
    categories: Vec<Named>,
}

#[derive(Deserialize)]
struct RawStructure {
    #[serde(rename = "$value", default)]
    items: Vec<RawStructureItem>,
}

/// The `ModelStructure` children counted here: FMI 2.0's `Derivatives` list, FMI 3.0's
/// `ContinuousStateDerivative` and `EventIndicator` elements.
#[derive(Deserialize)]
enum RawStructureItem {
    Derivatives(RawUnknowns),
    ContinuousStateDerivative(IgnoredAny),
    EventIndicator(IgnoredAny),
    #[serde(other)]
    Other,
}

#[derive(Deserialize)]
struct RawUnknowns {
    #[serde(rename = "Unknown", default)]
    unknowns: Vec<IgnoredAny>,
}

/// An element's attributes as written, in document order (local names: a namespace prefix is
/// dropped); its children and text are skipped.
struct Attributes(Vec<(String, String)>);

impl<'de> Deserialize<'de> for Attributes {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_map(AttributesVisitor)
    }
}

struct AttributesVisitor;

impl<'de> Visitor<'de> for AttributesVisitor {
    type Value = Attributes;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an element with attributes")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Attributes, A::Error> {
        let mut attributes = Vec::new();
        while let Some(key) = map.next_key::<String>()? {
            match key.strip_prefix('@') {
                Some(name) => {
                    let local = name.rsplit(':').next().unwrap_or(name).to_owned();
                    attributes.push((local, map.next_value::<String>()?));
                }
                None => {
                    map.next_value::<IgnoredAny>()?;
                }
            }
        }
        Ok(Attributes(attributes))
    }
}

fn names(list: Vec<Named>) -> Vec<String> {
    list.into_iter().filter_map(|n| n.name).collect()
}

/// (continuous states, FMI 3.0 event indicators) counted in the `ModelStructure` items.
fn structure_counts(items: &[RawStructureItem]) -> (usize, usize) {
    let mut counts = (0, 0);
    for item in items {
        match item {
            RawStructureItem::Derivatives(d) => counts.0 += d.unknowns.len(),
            RawStructureItem::ContinuousStateDerivative(_) => counts.0 += 1,
            RawStructureItem::EventIndicator(_) => counts.1 += 1,
            RawStructureItem::Other => {}
        }
    }
    counts
}

impl Declared {
    /// Reads the declared parts of a `modelDescription.xml` of either version.
    pub(super) fn read(xml: &str) -> Result<Declared, quick_xml::DeError> {
        let raw: RawDeclared = quick_xml::de::from_str(xml)?;
        let items = raw.model_structure.map(|s| s.items).unwrap_or_default();
        let (continuous_states, event_indicators) = structure_counts(&items);
        let counted_indicators = (event_indicators > 0).then(|| event_indicators.to_string());
        let unit_definitions: Vec<UnitDefinition> = raw
            .unit_definitions
            .map(|u| u.units)
            .unwrap_or_default()
            .into_iter()
            .filter_map(|u| {
                Some(UnitDefinition {
                    name: u.name?,
                    base: u.base.and_then(RawBaseUnit::parse),
                })
            })
            .collect();
        Ok(Declared {
            version: raw.version,
            author: raw.author,
            copyright: raw.copyright,
            license: raw.license,
            generation_date_and_time: raw.generation_date_and_time,
            variable_naming_convention: raw.variable_naming_convention,
            number_of_event_indicators: raw.number_of_event_indicators.or(counted_indicators),
            co_simulation: raw.co_simulation.map(|a| a.0),
            model_exchange: raw.model_exchange.map(|a| a.0),
            default_experiment: raw.default_experiment.map(|a| a.0).unwrap_or_default(),
            units: unit_definitions.iter().map(|u| u.name.clone()).collect(),
            unit_definitions,
            log_categories: names(raw.log_categories.map(|c| c.categories).unwrap_or_default()),
            continuous_states,
        })
    }
}
