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

/// URDF's numeric attributes, by element (as urdfdom reads them); other elements' attributes
/// are not URDF's (a `<collision>`'s `<verbose value="Yes"/>` is ignored by urdfdom).
const NUMERIC_ATTRS: &[(&str, &[&str])] = &[
    ("origin", &["xyz", "rpy", "quat_xyzw"]),
    ("mass", &["value"]),
    ("inertia", &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]),
    ("axis", &["xyz"]),
    ("limit", &["lower", "upper", "effort", "velocity"]),
    ("dynamics", &["damping", "friction"]),
    (
        "safety_controller",
        &[
            "soft_lower_limit",
            "soft_upper_limit",
            "k_position",
            "k_velocity",
        ],
    ),
    ("calibration", &["rising", "falling"]),
    ("mimic", &["multiplier", "offset"]),
    ("box", &["size"]),
    ("cylinder", &["radius", "length"]),
    ("capsule", &["radius", "length"]),
    ("sphere", &["radius"]),
    ("mesh", &["scale"]),
    ("color", &["rgba"]),
];

fn numeric_attrs(tag: &str) -> &'static [&'static str] {
    NUMERIC_ATTRS
        .iter()
        .find(|(t, _)| *t == tag)
        .map_or(&[], |(_, a)| a)
}

/// URDF's own top-level elements; the others (`<gazebo>`, `<transmission>`, `<ros2_control>`,
/// …) belong to other schemas, and urdfdom ignores them.
const URDF_ELEMENTS: &[&str] = &["link", "joint", "material"];

fn is_urdf_element(n: &roxmltree::Node) -> bool {
    n.is_element() && URDF_ELEMENTS.contains(&n.tag_name().name())
}

/// The document as urdf-rs should read it: what urdfdom ignores and urdf-rs would refuse
/// blanked out (other schemas' top-level elements; a `<texture/>` without a `filename`),
/// every newline kept so that lines stay where they were. The text itself when nothing is.
pub(super) fn urdf_only<'t>(doc: &roxmltree::Document, text: &'t str) -> std::borrow::Cow<'t, str> {
    let root = doc.root_element();
    let foreign = root
        .children()
        .filter(|n| n.is_element() && !is_urdf_element(n));
    let bare_textures = root
        .descendants()
        .filter(|n| n.has_tag_name("texture") && n.attribute("filename").is_none());
    // Blanking is idempotent: nested or overlapping ranges need no order.
    let ranges: Vec<std::ops::Range<usize>> =
        foreign.chain(bare_textures).map(|n| n.range()).collect();
    if ranges.is_empty() {
        return text.into();
    }
    let mut bytes = text.as_bytes().to_vec();
    for r in ranges {
        for b in &mut bytes[r] {
            if *b != b'\n' {
                *b = b' ';
            }
        }
    }
    // Only whole elements were blanked, each byte to an ASCII space: still UTF-8.
    String::from_utf8(bytes)
        .expect("blanking whole elements keeps UTF-8")
        .into()
}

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
    // NaN or infinity in any numeric attribute (infinity is allowed in <limit>: no limit), in
    // URDF's own elements (a <gazebo> block's `<material value="PR2/wheel_l">` is not one).
    let urdf_elements = root
        .children()
        .filter(|n| is_urdf_element(n))
        .flat_map(|n| n.descendants())
        .filter(|n| n.is_element());
    for n in urdf_elements {
        let numeric = numeric_attrs(n.tag_name().name());
        for a in n.attributes() {
            if !numeric.contains(&a.name()) {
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
