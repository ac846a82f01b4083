//! The one table of parameters and settings (`musclesim::muscle::PARAMS`, `SETTINGS`) against
//! `schemas/muscles.xsd` (names, ranges with their open or closed ends, defaults, choices) and
//! the README's parameter and settings tables (every cell): any disagreement fails.

use std::collections::BTreeMap;

use musclesim::muscle::{
    Bound, ParamInfo, Range, SettingKind, PARAMS, SETTINGS, TENDON_SLACK_LENGTH,
};

fn read(path: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap()
}

/// The value of `attr="..."` inside `tag`, if any.
fn attr<'a>(tag: &'a str, attr: &str) -> Option<&'a str> {
    let key = format!(" {attr}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(&tag[start..start + len])
}

/// Every `<xs:simpleType name=...>` of the schema with its range (min/max facets of its own
/// restriction) and its enumeration values.
fn simple_types(xsd: &str) -> BTreeMap<String, (Range, Vec<String>)> {
    let mut out = BTreeMap::new();
    for block in xsd.split("<xs:simpleType name=\"").skip(1) {
        let name = block[..block.find('"').unwrap()].to_string();
        let body = &block[..block.find("</xs:simpleType>").unwrap()];
        let facet = |f: &str| {
            body.find(&format!("<xs:{f} value=\""))
                .map(|i| attr(&body[i..], "value").unwrap().parse::<f64>().unwrap())
        };
        let lower = match (facet("minExclusive"), facet("minInclusive")) {
            (Some(x), None) => Bound::Open(x),
            (None, Some(x)) => Bound::Closed(x),
            _ => Bound::Unbounded,
        };
        let upper = match (facet("maxExclusive"), facet("maxInclusive")) {
            (Some(x), None) => Bound::Open(x),
            (None, Some(x)) => Bound::Closed(x),
            _ => Bound::Unbounded,
        };
        let choices = body
            .split("<xs:enumeration value=\"")
            .skip(1)
            .map(|e| e[..e.find('"').unwrap()].to_string())
            .collect();
        out.insert(name, (Range { lower, upper }, choices));
    }
    out
}

/// The first `<xs:attribute name="NAME" ...>` tag of the schema.
fn attribute_tag<'a>(xsd: &'a str, name: &str) -> &'a str {
    let start = xsd
        .find(&format!("<xs:attribute name=\"{name}\""))
        .unwrap_or_else(|| panic!("schemas/muscles.xsd declares no attribute `{name}`"));
    &xsd[start..start + xsd[start..].find('>').unwrap()]
}

fn schema_param(xsd: &str, types: &BTreeMap<String, (Range, Vec<String>)>, p: &ParamInfo) {
    let tag = attribute_tag(xsd, p.name);
    let ty = attr(tag, "type").unwrap();
    let (range, _) = &types[ty];
    assert_eq!(
        range, &p.range,
        "`{}`: schema type `{ty}` vs the table",
        p.name
    );
    assert_eq!(
        attr(tag, "default"),
        None,
        "`{}`: a parameter has no default",
        p.name
    );
}

#[test]
fn schema_agrees_with_the_table() {
    let xsd = read("schemas/muscles.xsd");
    let types = simple_types(&xsd);
    for p in PARAMS.iter().chain([&TENDON_SLACK_LENGTH]) {
        schema_param(&xsd, &types, p);
    }
    // The parameter names a rule may name, and the override names, are the table's.
    let (_, names) = &types["paramName"];
    let table: Vec<&str> = PARAMS.iter().map(|p| p.name).collect();
    assert_eq!(names, &table);
    let overrides = &xsd[xsd.find("<xs:simpleType name=\"overrideName\"").unwrap()..];
    let settings: Vec<&str> = SETTINGS.iter().map(|s| s.name).collect();
    assert!(overrides.contains(&format!("<xs:pattern value=\"{}\"/>", settings.join("|"))));
    assert!(overrides.contains(&format!(
        "<xs:pattern value=\"(.+\\.)?({})\"/>",
        table.join("|")
    )));
    for s in SETTINGS.iter() {
        let tag = attribute_tag(&xsd, s.name);
        let ty = attr(tag, "type").unwrap();
        let (range, choices) = &types[ty];
        let default = attr(tag, "default").unwrap_or_else(|| panic!("`{}` has no default", s.name));
        match s.kind {
            SettingKind::Number {
                default: d,
                range: r,
            } => {
                assert_eq!(range, &r, "`{}`: schema type `{ty}` vs the table", s.name);
                assert_eq!(default.parse::<f64>().unwrap(), d, "`{}` default", s.name);
            }
            SettingKind::Choice {
                default: d,
                choices: c,
            } => {
                assert_eq!(choices, c, "`{}`: the schema's choices", s.name);
                assert_eq!(default, d, "`{}` default", s.name);
            }
        }
    }
}

/// The rows of the README table whose header line is `header`, up to the first blank line.
fn readme_rows(readme: &str, header: &str) -> Vec<String> {
    let start = readme
        .find(header)
        .unwrap_or_else(|| panic!("README.md has no table `{header}`"));
    readme[start..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(str::to_string)
        .collect()
}

const PARAM_HEADER: &str = "| parameter | unit | range | paper (young adult) | meaning |";
const SETTING_HEADER: &str = "| setting | unit | default | range | meaning |";

fn param_row(p: &ParamInfo) -> String {
    let young = p.young_adult.map(|v| v.to_string()).unwrap_or("-".into());
    format!(
        "| `{}` | {} | {} | {young} | {} |",
        p.name, p.unit, p.range, p.doc
    )
}

#[test]
fn readme_tables_agree_with_the_table() {
    let readme = read("README.md");
    let params: Vec<String> = PARAMS
        .iter()
        .chain([&TENDON_SLACK_LENGTH])
        .map(param_row)
        .collect();
    assert_eq!(
        readme_rows(&readme, PARAM_HEADER),
        params,
        "expected rows:\n{}",
        params.join("\n")
    );
    let settings: Vec<String> = SETTINGS
        .iter()
        .map(|s| {
            let (default, range) = match s.kind {
                SettingKind::Number { default, range } => (default.to_string(), range.to_string()),
                SettingKind::Choice { default, choices } => (
                    format!("`{default}`"),
                    choices
                        .iter()
                        .map(|c| format!("`{c}`"))
                        .collect::<Vec<_>>()
                        .join(", "),
                ),
            };
            format!(
                "| `{}` | {} | {default} | {range} | {} |",
                s.name, s.unit, s.doc
            )
        })
        .collect();
    assert_eq!(
        readme_rows(&readme, SETTING_HEADER),
        settings,
        "expected rows:\n{}",
        settings.join("\n")
    );
}
