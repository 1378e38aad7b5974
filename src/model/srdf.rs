//! SRDF (MoveIt's semantic robot description): the `<disable_collisions>` pairs, the one part a
//! simulator of contact needs. Every other element (groups, states, end effectors, virtual
//! joints) is MoveIt's and is ignored.

use super::{Model, ModelError};
use std::path::Path;

/// A pair of links the SRDF says never to test against each other.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DisabledPair {
    pub link1: String,
    pub link2: String,
    /// `Adjacent`, `Never`, `Default`, `Always`, `User` or empty.
    pub reason: String,
    /// Line of the element in the file.
    pub line: u32,
}

/// The `<disable_collisions>` pairs of the SRDF at `path`.
pub fn read_srdf(path: &Path) -> Result<Vec<DisabledPair>, ModelError> {
    let file = path.display().to_string();
    // Bounded: an SRDF is a few hundred kB at most; refuse what cannot be one.
    const MAX_BYTES: u64 = 64 << 20;
    let len = std::fs::metadata(path)
        .map_err(|e| ModelError::Io {
            file: file.clone(),
            source: e,
        })?
        .len();
    if len > MAX_BYTES {
        return Err(ModelError::Invalid {
            file,
            at: String::new(),
            what: "robot".into(),
            msg: format!("{len} bytes is too large for an SRDF (at most {MAX_BYTES})"),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        file: file.clone(),
        source: e,
    })?;
    parse_srdf(&text, &file)
}

/// The `<disable_collisions>` pairs of an SRDF document; `file` names it in messages.
pub fn parse_srdf(text: &str, file: &str) -> Result<Vec<DisabledPair>, ModelError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let p = e.pos();
        ModelError::Xml {
            file: file.to_string(),
            line: p.row,
            col: p.col,
            msg: e.to_string(),
        }
    })?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(ModelError::Invalid {
            file: file.to_string(),
            at: ":1".into(),
            what: format!("<{}>", root.tag_name().name()),
            msg: "an SRDF's root element is <robot>".into(),
        });
    }
    let mut out = Vec::new();
    for n in root
        .children()
        .filter(|n| n.is_element() && n.tag_name().name() == "disable_collisions")
    {
        let line = doc.text_pos_at(n.range().start).row;
        let attr = |a: &str| {
            n.attribute(a).ok_or_else(|| ModelError::Invalid {
                file: file.to_string(),
                at: format!(":{line}"),
                what: "<disable_collisions>".into(),
                msg: format!("no '{a}' attribute"),
            })
        };
        out.push(DisabledPair {
            link1: attr("link1")?.to_string(),
            link2: attr("link2")?.to_string(),
            reason: n.attribute("reason").unwrap_or("").to_string(),
            line,
        });
    }
    Ok(out)
}

impl Model {
    /// Never test these link pairs against each other (an SRDF's `<disable_collisions>`).
    /// A link the model does not have is an error naming the SRDF's line, as MoveIt reports.
    pub fn disable_collisions(
        &mut self,
        pairs: &[DisabledPair],
        srdf: &str,
    ) -> Result<(), ModelError> {
        for p in pairs {
            let index = |name: &str| {
                self.frame_index(name).ok_or_else(|| ModelError::Invalid {
                    file: srdf.to_string(),
                    at: format!(":{}", p.line),
                    what: "<disable_collisions>".into(),
                    msg: format!("the URDF ({}) has no link '{name}'", self.source.display()),
                })
            };
            let (a, b) = (index(&p.link1)?, index(&p.link2)?);
            self.disabled_pairs.push((a.min(b), a.max(b)));
        }
        self.disabled_pairs.sort_unstable();
        self.disabled_pairs.dedup();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_pairs_and_names_the_line_of_a_bad_one() {
        let ok = "<robot name=\"r\">\n<group name=\"g\"/>\n\
                  <disable_collisions link1=\"a\" link2=\"b\" reason=\"Adjacent\"/>\n</robot>";
        let p = parse_srdf(ok, "r.srdf").unwrap();
        assert_eq!(p.len(), 1);
        assert_eq!(
            (p[0].link1.as_str(), p[0].link2.as_str(), p[0].line),
            ("a", "b", 3)
        );
        let bad = "<robot name=\"r\">\n\n<disable_collisions link1=\"a\"/>\n</robot>";
        let e = parse_srdf(bad, "r.srdf").unwrap_err().to_string();
        assert!(
            e.starts_with("r.srdf:3: <disable_collisions>: no 'link2'"),
            "{e}"
        );
        let e = parse_srdf("<robot><a></robot>", "r.srdf")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("r.srdf:1:"), "{e}");
        let e = parse_srdf("<urdf/>", "r.srdf").unwrap_err().to_string();
        assert!(e.contains("root element is <robot>"), "{e}");
    }
}
