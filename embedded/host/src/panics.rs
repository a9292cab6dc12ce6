//! `panic-sites`: every panicking path left in a linked image — the branches that lead to a
//! call of core's panic functions, found in the `objdump` disassembly and named through
//! addr2line — checked against the list of known kinds.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::Command;

use crate::list;
use crate::symbols::{short, strip_dir, symbolise};

/// One instruction of a disassembly.
struct Insn {
    addr: u64,
    mnem: String,
    ops: String,
    /// Branch target: address and function.
    target: Option<(u64, String)>,
}

/// One function of a disassembly.
struct Func {
    name: String,
    insns: Vec<Insn>,
}

/// Functions and instructions from `objdump -d -C` (branch targets resolved to functions).
fn disassemble(objdump: &str, elf: &Path) -> Result<Vec<Func>, String> {
    let out = Command::new(objdump)
        .args(["-d", "--no-show-raw-insn", "-C"])
        .arg(elf)
        .output()
        .map_err(|e| format!("{objdump}: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "{objdump} failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let mut funcs: Vec<Func> = Vec::new();
    for line in text.lines() {
        // "0000055c <cascade_ctrl_step_measured>:"
        if let Some(head) = line.strip_suffix(">:") {
            if let Some((addr, name)) = head.split_once(" <") {
                if u64::from_str_radix(addr.trim(), 16).is_ok() {
                    funcs.push(Func {
                        name: name.to_string(),
                        insns: Vec::new(),
                    });
                    continue;
                }
            }
        }
        // "     2aa:\tbl\t1738 <core::panicking::panic_bounds_check>"
        let mut cols = line.split('\t');
        let (Some(addr), Some(mnem)) = (cols.next(), cols.next()) else {
            continue;
        };
        let ops = cols.next().unwrap_or("").to_string();
        let Some(addr) = addr.trim().strip_suffix(':') else {
            continue;
        };
        let Ok(addr) = u64::from_str_radix(addr, 16) else {
            continue;
        };
        let mnem = mnem.trim().to_string();
        let mut target = None;
        if mnem.starts_with('b') || mnem.starts_with("cb") {
            if let (Some(l), Some(r)) = (ops.find('<'), ops.rfind('>')) {
                let sym = &ops[l + 1..r];
                let sym = match sym.rfind("+0x") {
                    Some(i) => &sym[..i],
                    None => sym,
                };
                let taddr = ops[..l]
                    .split(|c: char| c == ',' || c.is_whitespace())
                    .rfind(|t| !t.is_empty())
                    .and_then(|t| u64::from_str_radix(t, 16).ok());
                if let Some(ta) = taddr {
                    target = Some((ta, sym.to_string()));
                }
            }
        }
        if let Some(f) = funcs.last_mut() {
            f.insns.push(Insn {
                addr,
                mnem,
                ops,
                target,
            });
        }
    }
    Ok(funcs)
}

/// core's panic machinery (what a panicking path calls), and core's own internals.
fn is_core(name: &str) -> bool {
    name.starts_with("core::")
        || name.starts_with("<core::")
        || name.starts_with("compiler_builtins::")
}

fn ends_block(i: &Insn) -> bool {
    let m = i.mnem.as_str();
    m.starts_with("udf")
        || m == "b"
        || m == "b.n"
        || m == "b.w"
        || m.starts_with("bx")
        || (m.starts_with("pop") && i.ops.contains("pc"))
        || (m.starts_with("ldr") && i.ops.starts_with("pc"))
}

/// The conditional branches of `f` that lead to instruction `k`: branches into its block,
/// followed back through unconditional jumps (up to a few levels).
fn leads_into(f: &Func, k: usize, depth: usize, found: &mut Vec<u64>) {
    let mut b = k;
    while b > 0 && !ends_block(&f.insns[b - 1]) {
        b -= 1;
    }
    let (lo, hi) = (f.insns[b].addr, f.insns[k].addr);
    for (j, i) in f.insns.iter().enumerate() {
        let Some((a, s)) = &i.target else { continue };
        if *s != f.name || *a < lo || *a > hi {
            continue;
        }
        let m = i.mnem.as_str();
        let unconditional = m == "b" || m == "b.n" || m == "b.w";
        if unconditional && depth < 4 {
            leads_into(f, j, depth + 1, found);
        } else {
            found.push(i.addr);
        }
    }
}

/// Lists every panicking path left in a linked image: each check (the branch that leads to
/// a call of core's panic functions) keyed by the innermost non-core function at the check
/// and the panic function; fails on keys that are not in the allow list.
pub fn panic_sites(
    elf: &Path,
    objdump: &str,
    addr2line: &str,
    allow: Option<&Path>,
    step: Option<&str>,
) -> Result<bool, String> {
    let funcs = disassemble(objdump, elf)?;
    // core functions from which the panic handler is reachable.
    let mut panics: BTreeSet<String> = ["rust_begin_unwind".to_string()].into();
    loop {
        let before = panics.len();
        for f in funcs.iter().filter(|f| is_core(&f.name)) {
            if f.name.starts_with("core::panicking::")
                || f.insns
                    .iter()
                    .any(|i| i.target.as_ref().is_some_and(|t| panics.contains(&t.1)))
            {
                panics.insert(f.name.clone());
            }
        }
        if panics.len() == before {
            break;
        }
    }
    // Checks: in non-core code, the conditional branches that lead into a block calling a
    // panicking core function (through unconditional jumps, if any), or that call itself when
    // the block is only entered by falling through.
    let mut checks: Vec<(u64, String, String)> = Vec::new();
    for f in funcs
        .iter()
        .filter(|f| !is_core(&f.name) && f.name != "rust_begin_unwind")
    {
        for (k, call) in f.insns.iter().enumerate() {
            let Some((_, t)) = &call.target else { continue };
            if !panics.contains(t) {
                continue;
            }
            let mut found = Vec::new();
            leads_into(f, k, 0, &mut found);
            if found.is_empty() {
                found.push(call.addr);
            }
            found.sort_unstable();
            found.dedup();
            for a in found {
                checks.push((a, f.name.clone(), t.clone()));
            }
        }
    }
    // Functions the step can reach (to tell the step's checks from the others).
    let mut in_step: BTreeSet<String> = step.iter().map(|s| s.to_string()).collect();
    loop {
        let before = in_step.len();
        let callees: Vec<String> = funcs
            .iter()
            .filter(|f| in_step.contains(&f.name))
            .flat_map(|f| {
                f.insns
                    .iter()
                    .filter_map(|i| i.target.as_ref().map(|t| t.1.clone()))
            })
            .collect();
        in_step.extend(callees);
        if in_step.len() == before {
            break;
        }
    }
    let addrs: Vec<u64> = checks.iter().map(|s| s.0).collect();
    let chains = if addrs.is_empty() {
        Vec::new()
    } else {
        symbolise(addr2line, elf, &addrs)?
    };
    let mut keys: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for ((addr, func, target), frames) in checks.iter().zip(&chains) {
        let (inner, loc) = frames
            .iter()
            .find(|(f, _)| !(is_core(f) || f.contains(" as core::")))
            .map(|(f, l)| (short(f), strip_dir(l)))
            .unwrap_or_else(|| (short(func), "?".into()));
        let key = format!(
            "{inner} -> {}",
            target.rsplit("::").next().unwrap_or(target)
        );
        let where_ = if step.is_some() && in_step.contains(func) {
            " (step)"
        } else {
            ""
        };
        keys.entry(key)
            .or_default()
            .push(format!("0x{addr:x} {loc}{where_}"));
    }
    let allowed: Vec<String> = match allow {
        Some(p) => std::fs::read_to_string(p)
            .map_err(|e| format!("{}: {e}", p.display()))?
            .lines()
            .map(|l| l.split('#').next().unwrap_or("").trim().to_string())
            .filter(|l| !l.is_empty())
            .collect(),
        None => Vec::new(),
    };
    let mut unknown = 0;
    for (k, v) in &keys {
        let ok = allowed.iter().any(|a| a == k);
        if !ok {
            unknown += 1;
        }
        eprintln!(
            "embedded:   {} {k}: {} check(s) at {}",
            if ok { "known" } else { "NEW  " },
            v.len(),
            v.join(", ")
        );
    }
    let absent: Vec<&String> = allowed.iter().filter(|a| !keys.contains_key(*a)).collect();
    if !absent.is_empty() {
        eprintln!(
            "embedded:   (known kinds not in this image: {})",
            list(&absent, |a| a.to_string())
        );
    }
    let n: usize = keys.values().map(|v| v.len()).sum();
    if unknown > 0 {
        eprintln!(
            "embedded: {}: {n} panicking check(s); {unknown} kind(s) not in the known list: a new panicking path",
            elf.display()
        );
    } else {
        eprintln!(
            "embedded: {}: {n} panicking check(s), all of {} known kind(s)",
            elf.display(),
            keys.len()
        );
    }
    Ok(unknown == 0)
}
