//! Seeded byte-mutation and structure fuzz of the URDF reader: every mutant of a few real
//! robot descriptions must load or give a clean error (`Err`), never panic or hang.
//!
//! Stable toolchain, no fuzzing engine: a small seeded mutator (SplitMix64) applies 1 to 4
//! mutations per case, drawn from byte edits (flip, delete, duplicate, truncate, insert
//! an XML token) and structure edits (swap, duplicate or delete a tag, replace an attribute
//! value, nest a run of elements). A failing case prints its seed.

use motioncore::multibody::urdf::{from_urdf_str, from_urdf_str_floating, parse_urdf, ReadLimits};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

const TWO_LINK: &str = include_str!("../../tests/data/two_link.urdf");

/// A richer description: a tree with every joint type, visuals, materials, a texture, a
/// transmission, a gazebo block, quat_xyzw (URDF 1.1) and entities.
const TREE: &str = r#"<?xml version="1.0"?>
<robot name="tree &amp; co" version="1.1">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/><texture/></material>
  <link name="base"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="5"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
    <visual><geometry><mesh filename="package://x/base.dae" scale="1 1 1"/></geometry>
    <material name="grey"/></visual></link>
  <link name="l1"><inertial><origin xyz="0.2 0 0" quat_xyzw="0 0 0.3826834 0.9238795"/>
    <mass value="1.5"/><inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.03"/>
    </inertial><collision><geometry><box size="0.1 0.1 0.4"/></geometry></collision></link>
  <link name="l2"><inertial><mass value="0.7"/>
    <inertia ixx="0.004" ixy="0" ixz="0.0001" iyy="0.005" iyz="0" izz="0.006"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0 0.1 0" rpy="0.1 0.2 0.3"/><mass value="0.3"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link>
  <link name="tip"/>
  <link name="side"><inertial><mass value="0.2"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="3"/><dynamics damping="0.1"/></joint>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.4 0 0" quat_xyzw="0 0.7071068 0 0.7071068"/><axis xyz="0 1 0"/></joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0 0.3"/><axis xyz="0.6 0 0.8"/>
    <limit lower="0" upper="0.5" effort="50" velocity="1"/><mimic joint="j1"/></joint>
  <joint name="tool" type="fixed"><parent link="l3"/><child link="tip"/>
    <origin xyz="0 0 0.1"/></joint>
  <joint name="side" type="revolute"><parent link="base"/><child link="side"/>
    <origin xyz="0.1 0 0" rpy="1.5707963 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <transmission name="t1"><joint name="j1"/><actuator name="m1"/></transmission>
  <gazebo reference="l1"><plugin name="p">&lt;text&gt;<![CDATA[<raw/>]]></plugin></gazebo>
</robot>
"#;

const TOKENS: &[&str] = &[
    "<",
    ">",
    "/>",
    "</",
    "</joint>",
    "</link>",
    "</robot>",
    "<link name=\"z\"/>",
    "<joint name=\"k\" type=\"revolute\"><parent link=\"base\"/><child link=\"z\"/></joint>",
    "<inertial>",
    "<origin xyz=\"1 2 3\"/>",
    "\"",
    "'",
    "=",
    "&",
    "&amp;",
    "&#0;",
    "&#x110000;",
    "&#65;",
    "&undeclared;",
    "<!DOCTYPE robot [<!ENTITY e \"x\">]>",
    "<!DOCTYPE robot>",
    "<![CDATA[",
    "]]>",
    "<!--",
    "-->",
    "<?pi x?>",
    "<?xml version=\"1.0\"?>",
    "nan",
    "inf",
    "-1e308",
    "1e309",
    "1e-320",
    " ",
    "\n",
    "\u{0}",
    "\u{feff}",
    "\u{10ffff}",
    "é",
    "floating",
    "planar",
    "continuous",
    "fixed",
    "xmlns:a=\"u\"",
];

const VALUES: &[&str] = &[
    "",
    "nan",
    "-nan",
    "inf",
    "1e400",
    "-0",
    "0",
    "a",
    "0 0",
    "1 2 3 4",
    "0 0 0",
    "1e308 1e308 1e308",
    "-1",
    "revolute",
    "floating",
    "planar",
    "spherical",
    "fixed",
    "base",
    "l1",
    "tip",
    "&lt;",
    "0x10",
    "1_000",
    "+1",
    ".5",
    "5.",
];

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny seeded generator for the mutator.
struct Mix(u64);
impl Mix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
    fn pick<'a>(&mut self, xs: &[&'a str]) -> &'a str {
        xs[self.below(xs.len())]
    }
}

/// Byte offsets of every `<` (the starts of tags) in `b`.
fn tag_starts(b: &[u8]) -> Vec<usize> {
    b.iter()
        .enumerate()
        .filter(|(_, &c)| c == b'<')
        .map(|(i, _)| i)
        .collect()
}

/// The tag starting at `tags[k]`: up to the next `<` (or the end).
fn tag_span(b: &[u8], tags: &[usize], k: usize) -> (usize, usize) {
    (tags[k], tags.get(k + 1).copied().unwrap_or(b.len()))
}

fn mutate(r: &mut Mix, b: &mut Vec<u8>) {
    let n = b.len();
    match r.below(10) {
        0 if n > 0 => {
            let i = r.below(n);
            b[i] = r.next() as u8;
        }
        1 if n > 0 => {
            let i = r.below(n);
            let len = 1 + r.below(32);
            b.drain(i..(i + len).min(n));
        }
        2 if n > 0 => {
            let i = r.below(n);
            let len = 1 + r.below(64);
            let chunk = b[i..(i + len).min(n)].to_vec();
            let at = r.below(b.len() + 1);
            b.splice(at..at, chunk);
        }
        3 => {
            let at = r.below(n + 1);
            b.truncate(at);
        }
        4 | 5 => {
            let at = r.below(n + 1);
            let t = r.pick(TOKENS).as_bytes().to_vec();
            b.splice(at..at, t);
        }
        6 => {
            // swap two tags, or duplicate or delete one
            let tags = tag_starts(b);
            if tags.len() < 2 {
                return;
            }
            let k = r.below(tags.len());
            let (s, e) = tag_span(b, &tags, k);
            let chunk = b[s..e].to_vec();
            match r.below(3) {
                0 => {
                    b.drain(s..e);
                }
                1 => {
                    b.splice(s..s, chunk);
                }
                _ => {
                    let k2 = r.below(tags.len());
                    let (s2, e2) = tag_span(b, &tags, k2);
                    if e <= s2 || e2 <= s {
                        let other = b[s2..e2].to_vec();
                        let (first, second) = if s < s2 {
                            ((s, e, other), (s2, e2, chunk))
                        } else {
                            ((s2, e2, chunk), (s, e, other))
                        };
                        // replace the later span first so the earlier offsets stay valid
                        b.splice(second.0..second.1, second.2);
                        b.splice(first.0..first.1, first.2);
                    }
                }
            }
        }
        7 | 8 => {
            // replace one attribute value
            let quotes: Vec<usize> = b
                .windows(2)
                .enumerate()
                .filter(|(_, w)| w == b"=\"")
                .map(|(i, _)| i + 2)
                .collect();
            if quotes.is_empty() {
                return;
            }
            let s = quotes[r.below(quotes.len())];
            let e = b[s..]
                .iter()
                .position(|&c| c == b'"')
                .map_or(b.len(), |p| s + p);
            let v = r.pick(VALUES).as_bytes().to_vec();
            b.splice(s..e, v);
        }
        _ => {
            // a run of nested elements at a tag boundary (closed or not)
            let tags = tag_starts(b);
            let at = if tags.is_empty() {
                0
            } else {
                tags[r.below(tags.len())]
            };
            let k = 1 + r.below(400);
            let mut run = "<n a=\"1\">".repeat(k);
            if r.below(2) == 0 {
                run.push_str(&"</n>".repeat(k));
            }
            b.splice(at..at, run.into_bytes());
        }
    }
}

#[test]
fn mutated_urdfs_load_or_fail_cleanly() {
    let seeds = [TWO_LINK, TREE];
    for s in seeds {
        from_urdf_str(s).expect("an unmutated seed loads");
    }
    // (the two-link arm's base is massless: no floating base)
    from_urdf_str_floating(TREE).expect("the tree loads on a floating base");
    let cases = 5000u64;
    let t0 = Instant::now();
    let (mut ok, mut err) = (0usize, 0usize);
    let mut slowest = Duration::ZERO;
    for case in 0..cases {
        let mut r = Mix(0x5eed_0000 + case);
        let mut b = seeds[r.below(seeds.len())].as_bytes().to_vec();
        for _ in 0..1 + r.below(4) {
            mutate(&mut r, &mut b);
        }
        let text = String::from_utf8_lossy(&b).into_owned();
        let t = Instant::now();
        let out = catch_unwind(AssertUnwindSafe(|| {
            let fixed = from_urdf_str(&text);
            let floating = from_urdf_str_floating(&text);
            if let Ok(m) = &fixed {
                // what loaded is a tree of the file's joints: never more joints than
                // written, and as many coordinates as those joints have
                let joints = text.matches("<joint").count();
                let n = m.joint_names().len();
                assert!(n <= joints, "{n} joints from {joints} <joint> tags");
                assert_eq!(m.joint_types().len(), n);
                assert_eq!(
                    m.nq(),
                    m.joint_types().iter().map(|t| t.nq()).sum::<usize>()
                );
            }
            (fixed.is_ok(), floating.is_ok())
        }));
        let dt = t.elapsed();
        slowest = slowest.max(dt);
        match out {
            Ok((f, _)) => {
                if f {
                    ok += 1
                } else {
                    err += 1
                }
            }
            Err(_) => panic!(
                "case {case} (seed {:#x}) panicked on:\n{text}",
                0x5eed_0000 + case
            ),
        }
        // a hang guard, not a speed test: a linear-time read of a few kB takes microseconds
        assert!(
            dt < Duration::from_secs(5),
            "case {case} took {dt:?} on:\n{text}"
        );
    }
    eprintln!(
        "urdf fuzz: {cases} cases, {ok} loaded, {err} refused, slowest {slowest:?}, total {:?}",
        t0.elapsed()
    );
    // the mutator reaches both outcomes (a fuzz that only ever fails tests nothing)
    assert!(
        ok > cases as usize / 20 && err > cases as usize / 20,
        "{ok} {err}"
    );
}

#[test]
fn mutated_urdfs_meet_small_limits_cleanly() {
    // the same mutants against tight limits: the limit errors are clean too
    let small = ReadLimits {
        max_bytes: 2000,
        max_depth: 4,
        max_elements: 40,
    };
    for case in 0..1000u64 {
        let mut r = Mix(0x11_0000 + case);
        let mut b = TREE.as_bytes().to_vec();
        for _ in 0..1 + r.below(3) {
            mutate(&mut r, &mut b);
        }
        let text = String::from_utf8_lossy(&b).into_owned();
        let out = catch_unwind(AssertUnwindSafe(|| parse_urdf(&text, &small).is_ok()));
        assert!(out.is_ok(), "case {case} panicked on:\n{text}");
    }
}
