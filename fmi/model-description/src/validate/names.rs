//! Identifiers and variable names: a C identifier for `modelIdentifier`, and the two naming
//! conventions of section 2.2.9 (`flat`, `structured`).

const C_KEYWORDS: &[&str] = &[
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
    "_Bool",
    "_Complex",
    "_Imaginary",
];

/// Whether `s` is a valid C identifier (and not a C keyword).
pub fn is_c_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    match chars.next() {
        Some(c) if c.is_ascii_alphabetic() || c == '_' => {}
        _ => return false,
    }
    chars.all(|c| c.is_ascii_alphanumeric() || c == '_') && !C_KEYWORDS.contains(&s)
}

/// Whether `name` is legal under `variableNamingConvention="flat"`: a non-empty string without
/// carriage return, line feed or tab.
pub fn is_flat_name(name: &str) -> bool {
    !name.is_empty() && !name.contains(['\r', '\n', '\t'])
}

/// Whether `name` is legal under `variableNamingConvention="structured"` (section 2.2.9):
/// ```text
/// name        = identifier | "der(" identifier ["," unsignedInteger] ")"
/// identifier  = B-name [arrayIndices] {"." B-name [arrayIndices]}
/// B-name      = nondigit {digit | nondigit} | Q-name
/// Q-name      = "'" (Q-char | escape) {Q-char | escape} "'"
/// arrayIndices = "[" unsignedInteger {"," unsignedInteger} "]"
/// ```
pub fn is_structured_name(name: &str) -> bool {
    if let Some(rest) = name.strip_prefix("der(") {
        let b = rest.as_bytes();
        let Some(mut i) = identifier_end(b, 0) else {
            return false;
        };
        if b.get(i) == Some(&b',') {
            let start = i + 1;
            i = start;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
            if i == start {
                return false;
            }
        }
        return b.get(i) == Some(&b')') && i + 1 == b.len();
    }
    identifier_end(name.as_bytes(), 0) == Some(name.len())
}

/// Parses `identifier` from `i`; returns the end position.
fn identifier_end(b: &[u8], mut i: usize) -> Option<usize> {
    loop {
        i = bname_end(b, i)?;
        if b.get(i) == Some(&b'[') {
            i = array_indices_end(b, i)?;
        }
        if b.get(i) == Some(&b'.') {
            i += 1;
        } else {
            return Some(i);
        }
    }
}

fn bname_end(b: &[u8], i: usize) -> Option<usize> {
    let nondigit = |c: u8| c == b'_' || c.is_ascii_alphabetic();
    match b.get(i) {
        Some(&c) if nondigit(c) => {
            let mut j = i + 1;
            while j < b.len() && (nondigit(b[j]) || b[j].is_ascii_digit()) {
                j += 1;
            }
            Some(j)
        }
        Some(b'\'') => {
            let mut j = i + 1;
            let mut n = 0;
            loop {
                match b.get(j) {
                    None => return None,
                    Some(b'\'') if n > 0 => return Some(j + 1),
                    Some(b'\\') => match b.get(j + 1) {
                        Some(
                            b'\'' | b'"' | b'?' | b'\\' | b'a' | b'b' | b'f' | b'n' | b'r' | b't'
                            | b'v',
                        ) => j += 2,
                        _ => return None,
                    },
                    Some(&c) if is_qchar(c) => j += 1,
                    _ => return None,
                }
                n += 1;
            }
        }
        _ => None,
    }
}

fn is_qchar(c: u8) -> bool {
    c.is_ascii_alphanumeric() || b"_!#$%&()*+,-./:;<>=?@[]^{}|~ ".contains(&c)
}

fn array_indices_end(b: &[u8], i: usize) -> Option<usize> {
    let mut j = i + 1; // after '['
    loop {
        let start = j;
        while j < b.len() && b[j].is_ascii_digit() {
            j += 1;
        }
        if j == start {
            return None;
        }
        match b.get(j) {
            Some(b',') => j += 1,
            Some(b']') => return Some(j + 1),
            _ => return None,
        }
    }
}
