//! A tiny OBJ/OFF reader for tests and benchmarks only (the real readers
//! live in `reebrig::io`). Positions and polygons (fan-triangulated); no
//! welding, no validation beyond index range. Returns None on anything odd.
#![allow(dead_code)]

use std::path::Path;

/// (positions, triangles) or None.
pub fn read(path: &Path) -> Option<(Vec<[f64; 3]>, Vec<[u32; 3]>)> {
    let text = std::fs::read_to_string(path).ok()?;
    let ext = path.extension()?.to_str()?.to_ascii_lowercase();
    let (p, polys) = match ext.as_str() {
        "obj" => obj(&text)?,
        "off" => off(&text)?,
        _ => return None,
    };
    let mut f = Vec::new();
    for poly in polys {
        if poly.iter().any(|i| *i as usize >= p.len()) {
            return None;
        }
        for k in 1..poly.len().saturating_sub(1) {
            f.push([poly[0], poly[k], poly[k + 1]]);
        }
    }
    Some((p, f))
}

type Soup = (Vec<[f64; 3]>, Vec<Vec<u32>>);

fn obj(text: &str) -> Option<Soup> {
    let mut p = Vec::new();
    let mut f = Vec::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let c: Vec<f64> = it.take(3).map(|x| x.parse().ok()).collect::<Option<_>>()?;
                if c.len() != 3 {
                    return None;
                }
                p.push([c[0], c[1], c[2]]);
            }
            Some("f") => {
                let mut poly = Vec::new();
                for tok in it {
                    let i: i64 = tok.split('/').next()?.parse().ok()?;
                    let i = if i < 0 { p.len() as i64 + i } else { i - 1 };
                    if i < 0 {
                        return None;
                    }
                    poly.push(i as u32);
                }
                f.push(poly);
            }
            _ => {}
        }
    }
    Some((p, f))
}

fn off(text: &str) -> Option<Soup> {
    let mut toks = text
        .lines()
        .map(|l| l.split('#').next().unwrap_or(""))
        .flat_map(|l| l.split_whitespace());
    let head = toks.next()?;
    let nv: usize = if head == "OFF" {
        toks.next()?.parse().ok()?
    } else {
        head.strip_prefix("OFF")?.parse().ok()?
    };
    let nf: usize = toks.next()?.parse().ok()?;
    let _ne = toks.next()?;
    let mut p = Vec::with_capacity(nv);
    for _ in 0..nv {
        let mut c = [0.0; 3];
        for x in &mut c {
            *x = toks.next()?.parse().ok()?;
        }
        p.push(c);
    }
    let mut f = Vec::with_capacity(nf);
    for _ in 0..nf {
        let k: usize = toks.next()?.parse().ok()?;
        let mut poly = Vec::with_capacity(k);
        for _ in 0..k {
            poly.push(toks.next()?.parse().ok()?);
        }
        f.push(poly);
    }
    Some((p, f))
}
