//! Writing CSV, the one helper every table of the project is written with (a
//! [`Trace`](crate::Trace): `results.csv` and the co-simulation master's recording;
//! `cascade-fmu sweep`'s `sweep.csv`, `cascade-fmu replay`'s output): fields separated by
//! commas, quoted as RFC 4180 says (a field holding a comma, a double quote, CR or LF is put in
//! double quotes with its quotes doubled), one record per line ending in `\n`. How numbers
//! read is the caller's: each writer formats its own.

use std::borrow::Cow;

/// `s` as one CSV field: in double quotes, with every `"` doubled, if it holds a comma, a
/// double quote, CR or LF; as it is otherwise.
pub fn field(s: &str) -> Cow<'_, str> {
    if s.contains([',', '"', '\n', '\r']) {
        Cow::Owned(format!("\"{}\"", s.replace('"', "\"\"")))
    } else {
        Cow::Borrowed(s)
    }
}

/// Appends one record to `out`: the fields (each through [`field`]) separated by commas, and
/// a `\n`.
pub fn push_record<I>(out: &mut String, fields: I)
where
    I: IntoIterator,
    I::Item: AsRef<str>,
{
    for (k, f) in fields.into_iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        out.push_str(&field(f.as_ref()));
    }
    out.push('\n');
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_quoted_only_when_they_must_be() {
        assert_eq!(field("t_s"), "t_s");
        assert_eq!(field(""), "");
        assert_eq!(field("683:185"), "683:185");
        assert_eq!(field("a,b"), "\"a,b\"");
        assert_eq!(field("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(field("two\nlines"), "\"two\nlines\"");
        assert_eq!(field("cr\r"), "\"cr\r\"");
    }

    #[test]
    fn records_end_in_a_newline() {
        let mut s = String::new();
        push_record(&mut s, ["a", "b,c", ""]);
        push_record(&mut s, [1.5.to_string(), "x".to_string()]);
        push_record(&mut s, std::iter::empty::<&str>());
        assert_eq!(s, "a,\"b,c\",\n1.5,x\n\n");
    }
}
