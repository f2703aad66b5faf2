//! A WKT text as a plain tree, read with `proj4wkt`'s grammar-free parser and written back
//! out, so `.prj` quirks can be normalised before `proj4wkt` turns the text into a PROJ string.

use proj4wkt::parser::{Attribute, Processor, parse};

use super::CrsError;

/// Longest WKT text read (a `.prj` is a few hundred bytes).
const MAX_LEN: usize = 64 * 1024;
/// Deepest bracket nesting read (WKT2 reaches about 6); deeper text is refused before the
/// recursive parser sees it.
const MAX_DEPTH: usize = 24;

/// One attribute of a WKT node.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Attr {
    /// A quoted string, as written (doubled quotes kept).
    Quoted(String),
    /// A number, as written.
    Number(String),
    /// A bare word such as `EAST`.
    Label(String),
    /// A nested node.
    Node(Node),
}

/// One WKT node: `KEY[attr, attr, ...]`, the key in upper case.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Node {
    /// The keyword, upper case.
    pub key: String,
    /// The attributes in order.
    pub attrs: Vec<Attr>,
}

struct TreeBuilder;

impl<'a> Processor<'a> for TreeBuilder {
    type Err = std::convert::Infallible;
    type Output = Node;

    fn process<I>(&self, key: &'a str, _depth: usize, attrs: I) -> Result<Node, Self::Err>
    where
        I: Iterator<Item = Attribute<'a, Node>>,
    {
        let attrs = attrs
            .map(|a| match a {
                Attribute::Quoted(s) => Attr::Quoted(s.to_owned()),
                Attribute::Number(s) => Attr::Number(s.to_owned()),
                Attribute::Label(s) => Attr::Label(s.to_owned()),
                Attribute::Keyword(_, node) => Attr::Node(node),
            })
            .collect();
        Ok(Node {
            key: key.to_ascii_uppercase(),
            attrs,
        })
    }
}

/// The first characters of `text`, for messages.
pub(super) fn snippet(text: &str) -> String {
    let s: String = text.trim().chars().take(60).collect();
    if s.len() < text.trim().len() {
        format!("{s}...")
    } else {
        s
    }
}

/// Parses a WKT text: strips a byte-order mark and surrounding space, turns the WKT1
/// alternative brackets `(` `)` into `[` `]`, refuses over-long or over-deep text and
/// non-finite numbers.
pub(super) fn parse_wkt(text: &str) -> Result<Node, CrsError> {
    let text = text.trim_start_matches('\u{feff}').trim();
    let bad = |why: &str| CrsError::NotUnderstood(format!("{why}: {}", snippet(text)));
    if text.is_empty() {
        return Err(CrsError::NotUnderstood("empty WKT".into()));
    }
    if text.len() > MAX_LEN {
        return Err(bad("WKT longer than 64 KiB"));
    }
    let mut depth = 0usize;
    let mut quoted = false;
    let mut clean = String::with_capacity(text.len());
    for c in text.chars() {
        let c = match c {
            '"' => {
                quoted = !quoted;
                c
            }
            '(' if !quoted => '[',
            ')' if !quoted => ']',
            _ => c,
        };
        if !quoted {
            match c {
                '[' => depth += 1,
                ']' => depth = depth.saturating_sub(1),
                _ => {}
            }
            if depth > MAX_DEPTH {
                return Err(bad("WKT nested too deep"));
            }
        }
        clean.push(c);
    }
    let root = parse(&clean, &TreeBuilder).map_err(|_| bad("not readable as WKT"))?;
    root.check_numbers()?;
    Ok(root)
}

impl Node {
    /// A node with a quoted name and a number, e.g. `UNIT["metre",1]`.
    pub fn named(key: &str, name: &str, value: f64) -> Node {
        Node {
            key: key.into(),
            attrs: vec![Attr::Quoted(name.into()), Attr::Number(fmt_number(value))],
        }
    }

    fn check_numbers(&self) -> Result<(), CrsError> {
        for a in &self.attrs {
            match a {
                Attr::Number(s) if !s.parse::<f64>().is_ok_and(f64::is_finite) => {
                    return Err(CrsError::NotUnderstood(format!(
                        "{} has the number {s}, which is not finite",
                        self.key
                    )));
                }
                Attr::Node(n) => n.check_numbers()?,
                _ => {}
            }
        }
        Ok(())
    }

    /// The node's name: its first attribute when quoted (doubled quotes undone).
    pub fn name(&self) -> Option<String> {
        match self.attrs.first() {
            Some(Attr::Quoted(s)) => Some(s.replace("\"\"", "\"")),
            _ => None,
        }
    }

    /// Attribute `i` as a number.
    pub fn number(&self, i: usize) -> Option<f64> {
        match self.attrs.get(i) {
            Some(Attr::Number(s)) => s.parse().ok(),
            _ => None,
        }
    }

    /// The child nodes whose key is one of `keys`.
    pub fn children<'s>(&'s self, keys: &'s [&'s str]) -> impl Iterator<Item = &'s Node> + 's {
        self.attrs.iter().filter_map(move |a| match a {
            Attr::Node(n) if keys.contains(&n.key.as_str()) => Some(n),
            _ => None,
        })
    }

    /// The child nodes whose key is one of `keys`, mutable.
    pub fn children_mut<'s>(
        &'s mut self,
        keys: &'s [&'s str],
    ) -> impl Iterator<Item = &'s mut Node> + 's {
        self.attrs.iter_mut().filter_map(move |a| match a {
            Attr::Node(n) if keys.contains(&n.key.as_str()) => Some(n),
            _ => None,
        })
    }

    /// The first child node whose key is one of `keys`.
    pub fn child(&self, keys: &[&str]) -> Option<&Node> {
        self.attrs.iter().find_map(|a| match a {
            Attr::Node(n) if keys.contains(&n.key.as_str()) => Some(n),
            _ => None,
        })
    }

    /// The first node below this one (depth first) whose key is one of `keys`.
    pub fn find(&self, keys: &[&str]) -> Option<&Node> {
        self.attrs.iter().find_map(|a| match a {
            Attr::Node(n) if keys.contains(&n.key.as_str()) => Some(n),
            Attr::Node(n) => n.find(keys),
            _ => None,
        })
    }

    /// The first child node whose key is one of `keys`, mutable.
    pub fn child_mut(&mut self, keys: &[&str]) -> Option<&mut Node> {
        self.attrs.iter_mut().find_map(|a| match a {
            Attr::Node(n) if keys.contains(&n.key.as_str()) => Some(n),
            _ => None,
        })
    }

    /// Takes the first child node whose key is one of `keys` out of this node.
    pub fn take_child(&mut self, keys: &[&str]) -> Option<Node> {
        let i = self
            .attrs
            .iter()
            .position(|a| matches!(a, Attr::Node(n) if keys.contains(&n.key.as_str())))?;
        match self.attrs.remove(i) {
            Attr::Node(n) => Some(n),
            _ => None,
        }
    }

    /// Removes every child node whose key is one of `keys`.
    pub fn remove_children(&mut self, keys: &[&str]) {
        self.attrs
            .retain(|a| !matches!(a, Attr::Node(n) if keys.contains(&n.key.as_str())));
    }

    /// Appends a child node.
    pub fn push(&mut self, node: Node) {
        self.attrs.push(Attr::Node(node));
    }

    /// Sets attribute `i` (a number) to `value`.
    pub fn set_number(&mut self, i: usize, value: f64) {
        if let Some(a) = self.attrs.get_mut(i) {
            *a = Attr::Number(fmt_number(value));
        }
    }

    /// Sets the node's name (its first attribute).
    pub fn set_name(&mut self, name: &str) {
        match self.attrs.first_mut() {
            Some(a @ Attr::Quoted(_)) => *a = Attr::Quoted(name.into()),
            _ => self.attrs.insert(0, Attr::Quoted(name.into())),
        }
    }

    /// The `AUTHORITY["EPSG", code]` or `ID["EPSG", code]` of this node.
    pub fn epsg(&self) -> Option<u32> {
        let id = self
            .children(&["AUTHORITY", "ID"])
            .find(|n| n.name().is_some_and(|a| a.eq_ignore_ascii_case("EPSG")))?;
        match id.attrs.get(1)? {
            Attr::Number(s) | Attr::Quoted(s) => s.trim().parse().ok(),
            _ => None,
        }
    }

    /// The node written back as WKT.
    pub fn to_wkt(&self) -> String {
        let mut out = String::new();
        self.write(&mut out);
        out
    }

    fn write(&self, out: &mut String) {
        out.push_str(&self.key);
        out.push('[');
        for (i, a) in self.attrs.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            match a {
                Attr::Quoted(s) => {
                    out.push('"');
                    out.push_str(s);
                    out.push('"');
                }
                Attr::Number(s) | Attr::Label(s) => out.push_str(s),
                Attr::Node(n) => n.write(out),
            }
        }
        out.push(']');
    }
}

/// A number written so that it reads back exactly.
pub(super) fn fmt_number(x: f64) -> String {
    format!("{x:?}")
}
