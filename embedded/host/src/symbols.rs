//! Addresses to source: the inlined call chain of each PC from addr2line, and short names of
//! Rust functions and source locations for the reports.

use std::io::Write as _;
use std::path::Path;
use std::process::{Command, Stdio};

/// The inlined call chain of every PC via addr2line: (function, file:line) frames,
/// innermost first.
pub fn symbolise(
    tool: &str,
    elf: &Path,
    pcs: &[u64],
) -> Result<Vec<Vec<(String, String)>>, String> {
    let mut child = Command::new(tool)
        .args(["-f", "-i", "-C", "-a", "-e"])
        .arg(elf)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|e| format!("{tool}: {e}"))?;
    {
        let mut stdin = child.stdin.take().ok_or("addr2line stdin")?;
        for pc in pcs {
            writeln!(stdin, "0x{pc:x}").map_err(|e| e.to_string())?;
        }
    }
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    let text = String::from_utf8_lossy(&out.stdout);
    // Output: "0xADDR", then (function, file:line) pairs, innermost first.
    let mut res: Vec<Vec<(String, String)>> = Vec::new();
    let mut lines = text.lines();
    while let Some(l) = lines.next() {
        if l.starts_with("0x") {
            res.push(Vec::new());
            continue;
        }
        let loc = lines.next().unwrap_or("??:0").to_string();
        match res.last_mut() {
            Some(frames) => frames.push((l.to_string(), loc)),
            None => return Err("addr2line: unexpected output".into()),
        }
    }
    if res.len() != pcs.len() {
        return Err(format!(
            "addr2line gave {} answers for {} addresses",
            res.len(),
            pcs.len()
        ));
    }
    Ok(res)
}

/// Removes generic arguments: `Curves<R>` → `Curves`.
fn strip_generics(s: &str) -> String {
    let mut out = String::new();
    let mut depth = 0;
    for c in s.chars() {
        match c {
            '<' => depth += 1,
            '>' if depth > 0 => depth -= 1,
            _ if depth == 0 => out.push(c),
            _ => {}
        }
    }
    out
}

/// `controller::curves::Curves<R>::locate` → `Curves::locate`;
/// `<f32 as controller::real::Real>::sin_cos_turns` → `Real::sin_cos_turns`.
pub fn short(f: &str) -> String {
    let f = match (f.strip_prefix('<'), f.find(" as ")) {
        (Some(_), Some(i)) => f[i + 4..].replacen('>', "", 1),
        _ => f.to_string(),
    };
    let f = strip_generics(&f);
    let parts: Vec<&str> = f.split("::").filter(|p| !p.is_empty()).collect();
    match parts.len() {
        0 => f.clone(),
        1 => parts[0].to_string(),
        n => format!("{}::{}", parts[n - 2], parts[n - 1]),
    }
}

pub fn strip_dir(loc: &str) -> String {
    let file = loc.rsplit('/').next().unwrap_or(loc);
    file.split(" (").next().unwrap_or(file).to_string()
}
