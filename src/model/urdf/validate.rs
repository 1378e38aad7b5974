//! Structural checks on the raw XML, before urdf-rs (which accepts these silently), and the
//! line of each link and joint for error messages.

use super::ModelError;
use std::collections::BTreeMap;

/// Line numbers of `link` and `joint` elements, by name.
#[derive(Default)]
pub(super) struct Lines {
    pub links: BTreeMap<String, u32>,
    pub joints: BTreeMap<String, u32>,
}

const NUMERIC_ATTRS: &[&str] = &[
    "xyz",
    "rpy",
    "quat_xyzw",
    "value",
    "ixx",
    "ixy",
    "ixz",
    "iyy",
    "iyz",
    "izz",
    "lower",
    "upper",
    "effort",
    "velocity",
    "damping",
    "friction",
    "radius",
    "length",
    "size",
    "scale",
    "multiplier",
    "offset",
];

fn line_of(doc: &roxmltree::Document, n: &roxmltree::Node) -> u32 {
    doc.text_pos_at(n.range().start).row
}

/// Structural checks on the raw XML, before urdf-rs (which would accept these silently).
pub(super) fn prevalidate(doc: &roxmltree::Document, file: &str) -> Result<Lines, ModelError> {
    let invalid = |line: u32, what: String, msg: String| ModelError::Invalid {
        file: file.to_string(),
        at: format!(":{line}"),
        what,
        msg,
    };
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(invalid(
            line_of(doc, &root),
            format!("<{}>", root.tag_name().name()),
            "the top element of a URDF must be <robot>".into(),
        ));
    }
    // NaN or infinity in any numeric attribute (infinity is allowed in <limit>: no limit).
    for n in root.descendants().filter(|n| n.is_element()) {
        for a in n.attributes() {
            if !NUMERIC_ATTRS.contains(&a.name()) {
                continue;
            }
            for tok in a.value().split_whitespace() {
                match tok.parse::<f64>() {
                    Ok(x) if x.is_nan() || (x.is_infinite() && n.tag_name().name() != "limit") => {
                        return Err(invalid(
                            line_of(doc, &n),
                            format!("<{} {}=\"{}\">", n.tag_name().name(), a.name(), a.value()),
                            format!("{tok} is not a finite number"),
                        ));
                    }
                    Ok(_) => {}
                    Err(_) => {
                        return Err(invalid(
                            line_of(doc, &n),
                            format!("<{} {}=\"{}\">", n.tag_name().name(), a.name(), a.value()),
                            format!("'{tok}' is not a number"),
                        ));
                    }
                }
            }
        }
    }
    let mut lines = Lines::default();
    for n in root.children().filter(|n| n.has_tag_name("link")) {
        let line = line_of(doc, &n);
        let Some(name) = n.attribute("name") else {
            return Err(invalid(line, "<link>".into(), "has no name".into()));
        };
        if lines.links.insert(name.to_string(), line).is_some() {
            return Err(invalid(
                line,
                format!("link '{name}'"),
                "a link of this name is defined twice".into(),
            ));
        }
    }
    for n in root.children().filter(|n| n.has_tag_name("joint")) {
        let line = line_of(doc, &n);
        let Some(name) = n.attribute("name") else {
            return Err(invalid(line, "<joint>".into(), "has no name".into()));
        };
        let what = format!("joint '{name}'");
        if lines.joints.insert(name.to_string(), line).is_some() {
            return Err(invalid(
                line,
                what,
                "a joint of this name is defined twice".into(),
            ));
        }
        let ty = n.attribute("type").unwrap_or("");
        match ty {
            "revolute" | "continuous" | "prismatic" | "fixed" | "floating" => {}
            "planar" => {
                return Err(invalid(
                    line,
                    what,
                    "planar joints are not supported (model it as two prismatic joints and a \
                     revolute one)"
                        .into(),
                ))
            }
            other => {
                return Err(invalid(
                    line,
                    what,
                    format!(
                        "unknown joint type '{other}' (expected revolute, continuous, prismatic, \
                         fixed or floating)"
                    ),
                ))
            }
        }
        for side in ["parent", "child"] {
            let el = n.children().find(|c| c.has_tag_name(side));
            let link = el.and_then(|e| e.attribute("link"));
            match link {
                None => {
                    return Err(invalid(line, what, format!("has no <{side} link=\"…\"/>")));
                }
                Some(l) if !lines.links.contains_key(l) => {
                    return Err(invalid(
                        line,
                        what,
                        format!("its {side} link '{l}' is not defined in this URDF"),
                    ));
                }
                _ => {}
            }
        }
        if (ty == "revolute" || ty == "prismatic") && !n.children().any(|c| c.has_tag_name("limit"))
        {
            return Err(invalid(
                line,
                what,
                format!("a {ty} joint needs a <limit> (the URDF spec and urdfdom require one)"),
            ));
        }
    }
    Ok(lines)
}
