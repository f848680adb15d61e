//! A linear, non-recursive pre-scan of URDF text, run before the text reaches
//! urdf-rs.
//!
//! It does two things the parser cannot be trusted with:
//! - **Resource bounds.** urdf-rs builds a document tree with recursive
//!   functions (a few thousand nested elements overflow the stack and abort
//!   the process) and its XML parser looks up namespaces through every open
//!   element, so a deeply nested document takes quadratic time. The scan
//!   refuses text longer than [`URDF_MAX_BYTES`] and elements nested deeper
//!   than [`URDF_MAX_DEPTH`] in one pass over the bytes, with an explicit
//!   stack of at most [`URDF_MAX_DEPTH`] names.
//! - **Rate limits whatever the version.** urdf-rs 0.10 follows urdfdom and
//!   deletes the `acceleration`, `deceleration` and `jerk` attributes of
//!   `<limit>` unless `<robot version>` is 1.2 or later (`convert_joint_limit`
//!   in its `funcs.rs`), so a Panda URDF without `version="1.2"` loses them.
//!   The scan reads them from the raw text of each joint's `<limit>`
//!   whatever the version.
//!
//! The scan follows the lexical rules of RustyXML, the XML parser urdf-rs
//! uses: comments end at the first `--` (which must be followed by `>`),
//! CDATA sections at the first `]]>`, processing instructions at the first
//! `>` after a `?`, `<!DOCTYPE` at the first `>`; attribute values are quoted
//! with `"` or `'` and may contain `<` and `>`; attribute names run to `=`.
//! So it sees every element the parser would see. Where the parser would
//! fail, or the scan could lose track of the structure (an end tag that does
//! not match the open element, `--` inside a comment, an unquoted attribute
//! value), the scan rejects the text with [`KinematicsError::UrdfSyntax`]
//! and a line number rather than guessing. Text that ends inside a
//! construct (truncated text) is left to the parser, which reports it: no
//! element follows that the scan has not counted. Like the parser, the scan
//! stops at the end of the first root element.

use std::borrow::Cow;

use crate::error::{KinematicsError, UrdfSource};

/// Largest URDF accepted, in bytes (4 MiB), checked before parsing (for a
/// file, from its metadata before it is read). A real robot's URDF, which
/// references its meshes by file name, is well under 1 MB (the Panda's is
/// 4 kB, large humanoids a few hundred kB). The bound is set by the parser's
/// speed: urdf-rs needed 6.5 s for a 16 MiB URDF of flat links and 11 s for
/// 16 MiB nested 60 deep, but 1.2 s and 1.4 s for 4 MiB (release build,
/// shared 2-core Xeon).
pub const URDF_MAX_BYTES: usize = 4 * 1024 * 1024;

/// Deepest element nesting accepted, counting the root `<robot>` as depth 1.
/// URDF itself nests at most 5 deep (`robot/link/visual/geometry/mesh`),
/// vendor extensions such as `<gazebo>` plugins a few more; urdf-rs recurses
/// once per level, and 64 levels keep that far from any thread's stack
/// limit.
pub const URDF_MAX_DEPTH: usize = 64;

/// The rate-limit attributes of one `<joint>` that is a direct child of the
/// root element, in document order (the order of urdf-rs's
/// `Robot::joints`). `None` where the attribute is absent.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ScannedJoint {
    /// The joint's `name` attribute, with XML character references resolved.
    pub(crate) name: String,
    /// `<limit acceleration>` (rad/s² or m/s²).
    pub(crate) acceleration: Option<f64>,
    /// `<limit deceleration>` (rad/s² or m/s²).
    pub(crate) deceleration: Option<f64>,
    /// `<limit jerk>` (rad/s³ or m/s³).
    pub(crate) jerk: Option<f64>,
}

/// Refuses a text of `bytes` bytes if it is longer than [`URDF_MAX_BYTES`].
///
/// # Errors
/// [`KinematicsError::UrdfTooLarge`] naming `origin`.
pub(crate) fn check_size(bytes: u64, origin: &UrdfSource) -> Result<(), KinematicsError> {
    let limit = URDF_MAX_BYTES as u64;
    if bytes > limit {
        Err(KinematicsError::UrdfTooLarge {
            origin: origin.clone(),
            bytes,
            limit,
        })
    } else {
        Ok(())
    }
}

/// Checks size, nesting and lexical structure of `text` and returns the rate
/// limits of the root's `<joint>` children.
///
/// # Errors
/// [`KinematicsError::UrdfTooLarge`], [`KinematicsError::UrdfTooDeep`],
/// [`KinematicsError::UrdfSyntax`] and, for a rate-limit attribute that is
/// not a number, [`KinematicsError::InvalidLimitAttribute`]; all name
/// `origin`.
pub(crate) fn scan(text: &str, origin: &UrdfSource) -> Result<Vec<ScannedJoint>, KinematicsError> {
    check_size(text.len() as u64, origin)?;
    Scanner {
        text,
        bytes: text.as_bytes(),
        origin,
        stack: Vec::new(),
        joints: Vec::new(),
        root_closed: false,
    }
    .run()
}

/// What ended a start tag.
enum TagEnd {
    /// `>`: the element stays open.
    Open,
    /// `/>`: the element is empty.
    SelfClosing,
}

/// The outcome of scanning one construct: `Some(position after it)`, or
/// `None` if the text ends inside it (truncated text, which the parser
/// reports with its own message: nothing follows that it could recurse on).
type Step = Result<Option<usize>, KinematicsError>;

/// One attribute of a start tag, as written.
struct Attribute<'a> {
    name: &'a str,
    /// The value between the quotes, references not resolved.
    raw: &'a str,
    /// Position after the closing quote.
    end: usize,
}

struct Scanner<'a> {
    text: &'a str,
    bytes: &'a [u8],
    origin: &'a UrdfSource,
    /// Names of the open elements, root first; never longer than
    /// [`URDF_MAX_DEPTH`].
    stack: Vec<&'a str>,
    joints: Vec<ScannedJoint>,
    /// Whether the first root element has been closed.
    root_closed: bool,
}

impl<'a> Scanner<'a> {
    fn run(mut self) -> Result<Vec<ScannedJoint>, KinematicsError> {
        let mut pos = 0;
        while let Some(offset) = self.find_byte(pos, b'<') {
            let start = pos + offset;
            let rest = &self.bytes[start..];
            let after = if rest.starts_with(b"<?") {
                // RustyXML ends a processing instruction at the first `>`
                // after a `?`.
                self.find(start + 2, b"?")
                    .and_then(|question| self.find(question, b">"))
                    .map(|close| close + 1)
            } else if rest.starts_with(b"<!--") {
                match self.find(start + 4, b"--") {
                    Some(dashes) => match self.bytes.get(dashes + 2) {
                        Some(b'>') => Some(dashes + 3),
                        Some(_) => return Err(self.syntax(dashes, "`--` inside a comment")),
                        None => None,
                    },
                    None => None,
                }
            } else if rest.starts_with(b"<![CDATA[") {
                self.find(start + 9, b"]]>").map(|close| close + 3)
            } else if rest.starts_with(b"<!DOCTYPE") && rest.get(9).is_some_and(|b| is_space(*b)) {
                self.find(start + 9, b">").map(|close| close + 1)
            } else if rest.starts_with(b"<!") {
                return Err(self.syntax(start, "unsupported markup declaration after `<!`"));
            } else if rest.starts_with(b"</") {
                self.end_tag(start)?
            } else {
                self.start_tag(start)?
            };
            match after {
                // The parser stops at the end of the first root element.
                Some(_) if self.root_closed => break,
                Some(after) => pos = after,
                None => break,
            }
        }
        Ok(self.joints)
    }

    /// `</name>` at `start`: pops the open element it must match.
    fn end_tag(&mut self, start: usize) -> Step {
        let name_start = start + 2;
        let name_end = self.find_name_end(name_start, |b| is_space(b) || b == b'>');
        let close = self.skip_space(name_end);
        match self.bytes.get(close) {
            Some(b'>') => {}
            Some(_) => return Err(self.syntax(close, "expected `>` to close an end tag")),
            None => return Ok(None),
        }
        let name = &self.text[name_start..name_end];
        match self.stack.pop() {
            Some(open) if open == name => {}
            Some(_) => {
                return Err(self.syntax(start, "end tag does not match the open element"));
            }
            None => return Err(self.syntax(start, "end tag without an open element")),
        }
        self.root_closed = self.stack.is_empty();
        Ok(Some(close + 1))
    }

    /// `<name attr="value" …>` or `…/>` at `start`: checks the depth, records
    /// joint names and rate limits.
    fn start_tag(&mut self, start: usize) -> Step {
        let name_start = start + 1;
        let name_end = self.find_name_end(name_start, |b| is_space(b) || b == b'>' || b == b'/');
        if name_end == self.bytes.len() {
            return Ok(None);
        }
        let name = &self.text[name_start..name_end];
        if name.is_empty() {
            return Err(self.syntax(start, "`<` without an element name"));
        }
        let depth = self.stack.len() + 1;
        if depth > URDF_MAX_DEPTH {
            return Err(KinematicsError::UrdfTooDeep {
                origin: self.origin.clone(),
                element: name.to_owned(),
                line: self.line(start),
                limit: URDF_MAX_DEPTH,
            });
        }
        let local = local_name(name);
        let is_root_joint = depth == 2 && local == "joint";
        // The last recorded joint is the open root child `stack[1]`.
        let is_joint_limit = depth == 3
            && local == "limit"
            && self
                .stack
                .get(1)
                .is_some_and(|parent| local_name(parent) == "joint");
        if is_root_joint {
            self.joints.push(ScannedJoint {
                name: String::new(),
                acceleration: None,
                deceleration: None,
                jerk: None,
            });
        }

        let mut pos = name_end;
        let end = loop {
            pos = self.skip_space(pos);
            match self.bytes.get(pos) {
                None => return Ok(None),
                Some(b'>') => break TagEnd::Open,
                Some(b'/') => match self.bytes.get(pos + 1) {
                    Some(b'>') => {
                        pos += 1;
                        break TagEnd::SelfClosing;
                    }
                    Some(_) => {
                        return Err(self.syntax(pos, "expected `>` after `/` in a start tag"))
                    }
                    None => return Ok(None),
                },
                Some(_) => {
                    let Some(Attribute {
                        name: attribute,
                        raw,
                        end,
                    }) = self.attribute(pos)?
                    else {
                        return Ok(None);
                    };
                    if is_root_joint && attribute == "name" {
                        if let Some(joint) = self.joints.last_mut() {
                            joint.name = unescape(raw).map_or(raw.into(), Cow::into_owned);
                        }
                    } else if is_joint_limit {
                        self.record_rate_limit(attribute, raw, pos)?;
                    }
                    pos = end;
                }
            }
        };
        match end {
            TagEnd::Open => self.stack.push(name),
            TagEnd::SelfClosing => self.root_closed = self.stack.is_empty(),
        }
        Ok(Some(pos + 1))
    }

    /// One `name = "value"` (or `'value'`) at `start`: the name, the raw
    /// value and the position after the closing quote; `None` if the text
    /// ends first.
    fn attribute(&self, start: usize) -> Result<Option<Attribute<'a>>, KinematicsError> {
        // As in RustyXML, an attribute name runs to `=` or white space and
        // may contain any other character.
        let name_end = self.find_name_end(start, |b| is_space(b) || b == b'=');
        let equals = self.skip_space(name_end);
        match self.bytes.get(equals) {
            Some(b'=') => {}
            Some(_) => {
                return Err(self.syntax(equals, "expected `=` after an attribute name"));
            }
            None => return Ok(None),
        }
        let quote_at = self.skip_space(equals + 1);
        let quote = match self.bytes.get(quote_at) {
            Some(&quote @ (b'"' | b'\'')) => quote,
            Some(_) => {
                return Err(self.syntax(quote_at, "attribute value not enclosed in ' or \""));
            }
            None => return Ok(None),
        };
        let value_start = quote_at + 1;
        let Some(length) = self.find_byte(value_start, quote) else {
            return Ok(None);
        };
        let value_end = value_start + length;
        Ok(Some(Attribute {
            name: &self.text[start..name_end],
            raw: &self.text[value_start..value_end],
            end: value_end + 1,
        }))
    }

    /// Stores `acceleration`, `deceleration` or `jerk` of a joint's `<limit>`.
    fn record_rate_limit(
        &mut self,
        attribute: &str,
        raw: &str,
        at: usize,
    ) -> Result<(), KinematicsError> {
        let attribute: &'static str = match attribute {
            "acceleration" => "acceleration",
            "deceleration" => "deceleration",
            "jerk" => "jerk",
            _ => return Ok(()),
        };
        let value = unescape(raw).and_then(|text| text.trim().parse::<f64>().ok());
        let line = self.line(at);
        let Some(joint) = self.joints.last_mut() else {
            return Ok(());
        };
        let Some(value) = value else {
            return Err(KinematicsError::InvalidLimitAttribute {
                origin: self.origin.clone(),
                joint: joint.name.clone(),
                attribute,
                value: raw.to_owned(),
                line,
            });
        };
        let slot = match attribute {
            "acceleration" => &mut joint.acceleration,
            "deceleration" => &mut joint.deceleration,
            _ => &mut joint.jerk,
        };
        *slot = Some(value);
        Ok(())
    }

    /// Offset from `from` of the next `byte`, if any.
    fn find_byte(&self, from: usize, byte: u8) -> Option<usize> {
        self.bytes.get(from..)?.iter().position(|b| *b == byte)
    }

    /// Position of the next `pattern` at or after `from`, if any.
    fn find(&self, from: usize, pattern: &[u8]) -> Option<usize> {
        self.bytes
            .get(from..)
            .and_then(|rest| rest.windows(pattern.len()).position(|w| w == pattern))
            .map(|offset| from + offset)
    }

    /// First position at or after `from` whose byte ends a name (or the end
    /// of the text). Names end only at ASCII bytes, so the result is a
    /// character boundary.
    fn find_name_end(&self, from: usize, ends: impl Fn(u8) -> bool) -> usize {
        self.bytes
            .get(from..)
            .and_then(|rest| rest.iter().position(|b| ends(*b)))
            .map_or(self.bytes.len(), |offset| from + offset)
    }

    /// First position at or after `from` that is not XML white space.
    fn skip_space(&self, from: usize) -> usize {
        self.find_name_end(from, |b| !is_space(b))
    }

    /// 1-based line of byte `pos`, counted only when an error is reported.
    fn line(&self, pos: usize) -> usize {
        let end = pos.min(self.bytes.len());
        1 + self.bytes[..end].iter().filter(|b| **b == b'\n').count()
    }

    fn syntax(&self, pos: usize, detail: &'static str) -> KinematicsError {
        KinematicsError::UrdfSyntax {
            origin: self.origin.clone(),
            line: self.line(pos),
            detail,
        }
    }
}

/// XML white space, as RustyXML treats it.
fn is_space(byte: u8) -> bool {
    matches!(byte, b' ' | b'\t' | b'\r' | b'\n')
}

/// The part of a qualified name after its prefix, as urdf-rs compares names.
fn local_name(name: &str) -> &str {
    name.split_once(':').map_or(name, |(_, local)| local)
}

/// Resolves the XML predefined entities and character references of an
/// attribute value; `None` for an unknown or malformed reference (which the
/// parser rejects too).
fn unescape(raw: &str) -> Option<Cow<'_, str>> {
    if !raw.contains('&') {
        return Some(Cow::Borrowed(raw));
    }
    let mut out = String::with_capacity(raw.len());
    let mut rest = raw;
    while let Some(amp) = rest.find('&') {
        out.push_str(&rest[..amp]);
        let after = &rest[amp + 1..];
        let semicolon = after.find(';')?;
        let entity = &after[..semicolon];
        let character = match entity {
            "lt" => '<',
            "gt" => '>',
            "amp" => '&',
            "quot" => '"',
            "apos" => '\'',
            _ => {
                let code = if let Some(hex) = entity.strip_prefix("#x") {
                    u32::from_str_radix(hex, 16).ok()?
                } else {
                    entity.strip_prefix('#')?.parse::<u32>().ok()?
                };
                char::from_u32(code)?
            }
        };
        out.push(character);
        rest = &after[semicolon + 1..];
    }
    out.push_str(rest);
    Some(Cow::Owned(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan_text(text: &str) -> Result<Vec<ScannedJoint>, KinematicsError> {
        scan(text, &UrdfSource::Text)
    }

    #[test]
    fn markup_that_may_hold_angle_brackets_is_skipped() {
        let text = r#"<?xml version="1.0"?>
<!DOCTYPE robot>
<!-- a comment with <tags> and </tags> -->
<robot name="r" note='a > b < c'>
  <![CDATA[ <not><an><element> ]]>
  <?pi with <angle> brackets ?>
  <joint name="a&amp;b" type="revolute">
    <origin xyz="0 0 0"></origin>
    <limit velocity="1" acceleration=" 2.5 " deceleration="&#50;" jerk='30'/>
  </joint>
  <link name="x"><joint name="nested"><limit acceleration="9"/></joint></link>
</robot>
<trailing><ignored>"#;
        let joints = scan_text(text).unwrap();
        assert_eq!(
            joints,
            [ScannedJoint {
                name: "a&b".to_owned(),
                acceleration: Some(2.5),
                deceleration: Some(2.0),
                jerk: Some(30.0),
            }]
        );
    }

    #[test]
    fn nesting_is_counted_on_open_elements_only() {
        let nested = |depth: usize| {
            format!(
                "<robot>{}{}</robot>",
                "<a>".repeat(depth - 1),
                "</a>".repeat(depth - 1)
            )
        };
        assert!(scan_text(&nested(URDF_MAX_DEPTH)).is_ok());
        let error = scan_text(&nested(URDF_MAX_DEPTH + 1)).unwrap_err();
        assert!(matches!(
            error,
            KinematicsError::UrdfTooDeep { line: 1, limit: URDF_MAX_DEPTH, ref element, .. }
                if element == "a"
        ));
        // Self-closing siblings do not add up.
        let flat = format!("<robot>{}</robot>", "<a/>".repeat(10 * URDF_MAX_DEPTH));
        assert!(scan_text(&flat).is_ok());
    }

    #[test]
    fn structure_the_scan_cannot_follow_is_a_syntax_error() {
        for text in [
            "<robot><a></b></robot>",
            "<robot><!-- x -- y --></robot>",
            "<robot a=b></robot>",
            "<robot a b=\"1\"></robot>",
            "<robot/ >",
            "<robot></robot x>",
            "<robot><!ELEMENT x></robot>",
            "<robot>< a/></robot>",
            "</robot>",
        ] {
            assert!(
                matches!(scan_text(text), Err(KinematicsError::UrdfSyntax { .. })),
                "{text}"
            );
        }
    }

    #[test]
    fn truncated_text_is_left_to_the_parser() {
        for text in [
            "<robot><!-- open",
            "<robot><!-- open --",
            "<robot><![CDATA[ open",
            "<robot><? open",
            "<robot><a",
            "<robot><a b",
            "<robot><a b=",
            "<robot a=\"open></robot>",
            "<robot/",
            "<robot></robot",
            "<robot><a>",
            "<",
        ] {
            assert!(scan_text(text).is_ok(), "{text}");
        }
    }

    #[test]
    fn attribute_names_run_to_the_equals_sign_as_in_the_parser() {
        // RustyXML reads `b><c><c` as one attribute name: no nested elements.
        let joints = scan_text(r#"<robot b><c><c="1"><joint name="j"/></robot>"#).unwrap();
        assert_eq!(joints.len(), 1);
    }

    #[test]
    fn rate_limit_values_that_are_not_numbers_name_joint_and_line() {
        let text = "<robot>\n<joint name=\"j\">\n<limit jerk=\"fast\"/></joint></robot>";
        let error = scan_text(text).unwrap_err();
        assert!(matches!(
            error,
            KinematicsError::InvalidLimitAttribute { line: 3, attribute: "jerk", ref joint, ref value, .. }
                if joint == "j" && value == "fast"
        ));
    }

    #[test]
    fn unescape_resolves_references_and_refuses_unknown_ones() {
        assert_eq!(unescape("1&#x30;&lt;").as_deref(), Some("10<"));
        assert_eq!(unescape("&nbsp;"), None);
        assert_eq!(unescape("&amp"), None);
    }

    #[test]
    fn size_is_checked_first() {
        assert!(check_size(URDF_MAX_BYTES as u64, &UrdfSource::Text).is_ok());
        assert!(matches!(
            check_size(URDF_MAX_BYTES as u64 + 1, &UrdfSource::Text),
            Err(KinematicsError::UrdfTooLarge { .. })
        ));
    }
}
