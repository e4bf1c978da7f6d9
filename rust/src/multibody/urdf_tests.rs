//! The URDF reader on real-world quirks and hostile input (no Python).

use super::crba::crba;
use super::urdf::{
    from_urdf_file, from_urdf_str, from_urdf_str_floating_with, from_urdf_str_with, parse_urdf,
    read_urdf_file, ReadLimits, UrdfOptions, ALLOW_INDEFINITE_INERTIA,
};
use super::Data;
use crate::error::Error;
use std::time::{Duration, Instant};

const TWO_LINK: &str = include_str!("../../../tests/data/two_link.urdf");

/// One revolute joint about z carrying link "b" with the given `<inertial>` body.
fn one_joint(inertial: &str) -> String {
    format!(
        r#"<robot name="r"><link name="a"/><link name="b"><inertial>{inertial}</inertial></link>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
    )
}

fn err(text: &str) -> String {
    from_urdf_str(text).unwrap_err().to_string()
}

#[test]
fn visual_only_and_unknown_elements_never_stop_a_load() {
    // The iCub / Romeo pattern: a <texture/> without filename inside a material; plus
    // unknown tags at every level, a <gazebo> block holding a <link>, text, comments,
    // CDATA, processing instructions and a DOCTYPE without entities.
    let text = r#"<?xml version="1.0" encoding="UTF-8"?>
<!DOCTYPE robot>
<?xml-stylesheet href="x"?>
<robot name="quirks" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <material name="m"><color rgba="1 0 0 1"/><texture /></material>
  <gazebo reference="b"><link name="not_a_link"/><plugin>text &amp; more<![CDATA[<x>]]></plugin></gazebo>
  <link name="a">
    <visual><geometry><mesh/></geometry><material name=""><texture/></material></visual>
    <collision><geometry><box size="not numbers"/></geometry></collision>
    <unknown_tag with="attrs"><deeper/></unknown_tag>
  </link>
  <link name="b">
    <inertial><origin xyz="0 0 0.5"/><mass value="2"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="0.25"/><extra/></inertial>
    <inertial><mass value="1000"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="3" velocity="4"/><dynamics damping="0.1"/>
    <mimic joint="x"/><safety_controller k_velocity="1"/><calibration rising="0"/></joint>
  <transmission name="t"><joint name="j"/></transmission>
  <!-- a comment -->
</robot>"#;
    let m = from_urdf_str(text).unwrap();
    assert_eq!(m.joint_names(), ["j"]);
    let names: Vec<&str> = m.frames().iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["a", "b"]);
    // the first <inertial> counts: M = izz = 0.25 (centre of mass on the axis)
    let mut d = Data::new(&m);
    let mut mm = [0.0];
    crba(&m, &mut d, &[0.3], &mut mm).unwrap();
    assert!((mm[0] - 0.25).abs() < 1e-15, "{mm:?}");
    let l = m.limits()[0];
    assert_eq!(
        (l.lower, l.upper, l.effort, l.velocity),
        (-1.0, 1.0, 3.0, 4.0)
    );
}

#[test]
fn quat_xyzw_from_urdf_1_1_equals_rpy() {
    let joint = |origin: &str, version: &str| {
        format!(
            r#"<robot name="r" {version}><link name="a"/><link name="b"><inertial>
<origin xyz="0.3 0 0"/><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/>
</inertial></link><link name="c"><inertial><origin xyz="0.1 0.2 0"/><mass value="1"/>
<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/></inertial></link>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
<joint name="k" type="revolute"><parent link="b"/><child link="c"/>{origin}<axis xyz="0 0 1"/></joint>
</robot>"#
        )
    };
    // a rotation of pi/2 about x: rpy "1.5707963267948966 0 0" = quaternion (sin 45, 0, 0, cos 45)
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let rpy = from_urdf_str(&joint(
        r#"<origin xyz="1 0 0" rpy="1.5707963267948966 0 0"/>"#,
        "",
    ))
    .unwrap();
    let quat = from_urdf_str(&joint(
        &format!(r#"<origin xyz="1 0 0" quat_xyzw="{h} 0 0 {h}"/>"#),
        r#"version="1.1""#,
    ))
    .unwrap();
    let mass = |m: &super::Model<f64>| {
        let mut d = Data::new(m);
        let mut mm = [0.0; 4];
        crba(m, &mut d, &[0.4, -0.7], &mut mm).unwrap();
        mm
    };
    let (a, b) = (mass(&rpy), mass(&quat));
    for k in 0..4 {
        assert!((a[k] - b[k]).abs() < 1e-14, "{a:?} {b:?}");
    }
    // before URDF 1.1, quat_xyzw is not part of the format and is ignored, as in urdfdom
    let old = from_urdf_str(&joint(
        &format!(r#"<origin xyz="1 0 0" quat_xyzw="{h} 0 0 {h}"/>"#),
        "",
    ))
    .unwrap();
    let o = mass(&old);
    assert!((0..4).any(|k| (o[k] - a[k]).abs() > 1e-3), "{o:?} {a:?}");
    let e = err(&joint(
        r#"<origin rpy="0 0 0" quat_xyzw="0 0 0 1"/>"#,
        r#"version="1.1""#,
    ));
    assert!(e.contains("joint \"k\"") && e.contains("quat_xyzw"), "{e}");
}

#[test]
fn numbers_are_checked_where_they_are_read() {
    let e = err(&one_joint(
        r#"<origin rpy="nan 0 0"/><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>"#,
    ));
    assert!(
        e.contains("link \"b\"") && e.contains("rpy") && e.contains("finite"),
        "{e}"
    );
    let e = err(&one_joint(
        r#"<mass value="1 2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>"#,
    ));
    assert!(e.contains("<mass>") && e.contains("one number"), "{e}");
    let e = err(&one_joint(r#"<mass value="1"/><inertia ixx="1"/>"#));
    assert!(e.contains("<inertia>") && e.contains("ixy"), "{e}");
    let e = err(&one_joint(
        r#"<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>"#,
    ));
    assert!(e.contains("link \"b\"") && e.contains("<mass"), "{e}");
    let e = err(
        r#"<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute">
<parent link="a"/><child link="b"/><axis xyz="0 inf 1"/></joint></robot>"#,
    );
    assert!(
        e.contains("joint \"j\"") && e.contains("axis") && e.contains("finite"),
        "{e}"
    );
    let e = err(
        r#"<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="hinge">
<parent link="a"/><child link="b"/></joint></robot>"#,
    );
    assert!(e.contains("joint \"j\"") && e.contains("\"hinge\""), "{e}");
    let e = err(
        r#"<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="fixed">
<parent link="a"/></joint></robot>"#,
    );
    assert!(e.contains("joint \"j\"") && e.contains("<child"), "{e}");
    let e = err(r#"<robot><link name="a"/></robot>"#);
    assert!(e.contains("<robot>") && e.contains("name"), "{e}");
    let e = err(r#"<model name="r"><link name="a"/></model>"#);
    assert!(e.contains("root element must be <robot>"), "{e}");
    let e = err(r#"<robot name="r"><link name="a"/></robot><robot name="s"/>"#);
    assert!(e.contains("after the root"), "{e}");
    // a <limit> without velocity (required by the URDF format)
    let e = err(
        r#"<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute">
<parent link="a"/><child link="b"/><limit lower="0" upper="1" effort="1"/></joint></robot>"#,
    );
    assert!(
        e.contains("joint \"j\" <limit>") && e.contains("velocity"),
        "{e}"
    );
}

#[test]
fn indefinite_inertia_is_refused_by_default_and_accepted_by_the_option() {
    // [[1, 2], [2, 1]] in x-y has eigenvalues 3 and -1: not positive semi-definite
    let text = one_joint(
        r#"<mass value="1"/><inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="0.5"/>"#,
    );
    let e = err(&text);
    assert!(
        e.contains("link \"b\"") && e.contains("positive") && e.contains(ALLOW_INDEFINITE_INERTIA),
        "{e}"
    );
    assert_eq!(ALLOW_INDEFINITE_INERTIA, "allow_indefinite_inertia");
    assert!(!UrdfOptions::default().allow_indefinite_inertia);
    let opts = UrdfOptions {
        allow_indefinite_inertia: true,
        ..UrdfOptions::DEFAULT
    };
    // accepted, and used as written: about z through the centre of mass, M = izz
    let m = from_urdf_str_with(&text, &opts).unwrap();
    let mut d = Data::new(&m);
    let mut mm = [0.0];
    crba(&m, &mut d, &[1.1], &mut mm).unwrap();
    assert_eq!(mm[0], 0.5);
    // the option does not switch off the other checks
    let neg = one_joint(
        r#"<mass value="-1"/><inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="0.5"/>"#,
    );
    let e = from_urdf_str_with(&neg, &opts).unwrap_err().to_string();
    assert!(e.contains("mass"), "{e}");
    // the floating-base loader takes the same option
    let e = from_urdf_str_floating_with(&text, &UrdfOptions::DEFAULT)
        .unwrap_err()
        .to_string();
    assert!(e.contains(ALLOW_INDEFINITE_INERTIA), "{e}");
    let base = format!(
        r#"<robot name="r"><link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>{}"#,
        &text[text.find("<link name=\"b\"").unwrap()..]
    );
    assert!(from_urdf_str_floating_with(&base, &opts).is_ok());
}

#[test]
fn entities_and_dtds_are_refused() {
    let laughs = r#"<?xml version="1.0"?>
<!DOCTYPE robot [
 <!ENTITY lol "lol">
 <!ENTITY lol1 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
 <!ENTITY lol2 "&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;&lol1;">
 <!ENTITY lol9 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
]>
<robot name="&lol9;"><link name="a">&lol9;</link></robot>"#;
    let e = err(laughs);
    assert!(e.contains("entity") && e.contains("refused"), "{e}");
    let external = r#"<?xml version="1.0"?>
<!DOCTYPE robot [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>
<robot name="r"><link name="&xxe;"/></robot>"#;
    let e = err(external);
    assert!(e.contains("entity") && e.contains("refused"), "{e}");
    // an undeclared entity, in an attribute and in text
    let e = err(r#"<robot name="&lol9;"><link name="a"/></robot>"#);
    assert!(e.contains("entit"), "{e}");
    let e = err(r#"<robot name="r"><link name="a">&lol9;</link></robot>"#);
    assert!(e.contains("unknown entity &lol9;"), "{e}");
    // the predefined ones and character references are read
    let m =
        from_urdf_str(r#"<robot name="a&amp;b&#x43;"><link name="&lt;a&gt;"/></robot>"#).unwrap();
    assert_eq!(m.name, "a&bC");
    assert_eq!(m.frames()[0].name, "<a>");
}

#[test]
fn nesting_is_bounded_and_linear_and_never_overflows_the_stack() {
    // 20,000 deep inside <robot> (a stack overflow in a recursive parser)
    let deep = format!(
        "<robot name='r'><link name='a'/>{}{}</robot>",
        "<x>".repeat(20_000),
        "</x>".repeat(20_000)
    );
    let e = err(&deep);
    assert!(e.contains("depth limit of 256") && e.contains("257"), "{e}");
    // 300,000 unclosed tags: the depth limit stops the read at the 257th
    let t0 = Instant::now();
    let unclosed = format!("<robot name='r'>{}", "<x>".repeat(300_000));
    let e = err(&unclosed);
    assert!(e.contains("depth limit"), "{e}");
    // with the depth limit lifted, the same file is still read in linear time to its end
    // (the bound below only guards against a hang: linear time takes milliseconds)
    let lifted = ReadLimits {
        max_depth: usize::MAX,
        ..ReadLimits::DEFAULT
    };
    let e = parse_urdf(&unclosed, &lifted).unwrap_err().to_string();
    assert!(e.contains("unclosed") && e.contains("300001"), "{e}");
    let closed = format!(
        "<robot name='r'><link name='a'/>{}{}</robot>",
        "<x>".repeat(300_000),
        "</x>".repeat(300_000)
    );
    let r = parse_urdf(&closed, &lifted).unwrap();
    assert_eq!(r.links.len(), 1);
    assert!(t0.elapsed() < Duration::from_secs(20), "{:?}", t0.elapsed());
}

#[test]
fn size_and_element_count_are_bounded() {
    let small = ReadLimits {
        max_bytes: 100,
        max_depth: 8,
        max_elements: 5,
    };
    let e = parse_urdf(TWO_LINK, &small).unwrap_err().to_string();
    assert!(
        e.contains(&format!("{} bytes", TWO_LINK.len())) && e.contains("limit of 100 bytes"),
        "{e}"
    );
    let many = format!("<robot name='r'>{}</robot>", "<link name='a'/>".repeat(3));
    let wide = ReadLimits {
        max_bytes: 1 << 20,
        ..small
    };
    assert!(parse_urdf(&many, &wide).is_ok());
    let many = format!("<robot name='r'>{}</robot>", "<x/>".repeat(5));
    let e = parse_urdf(&many, &wide).unwrap_err().to_string();
    assert!(e.contains("limit of 5 elements"), "{e}");
    // the default element limit, on a text under the default size limit
    let e = err(&format!(
        "<robot name='r'>{}</robot>",
        "<x/>".repeat(ReadLimits::DEFAULT.max_elements)
    ));
    assert!(e.contains("limit of 4000000 elements"), "{e}");
}

#[test]
fn many_attributes_are_read_in_linear_time() {
    let attrs: String = (0..100_000).map(|k| format!(" a{k}=\"{k}\"")).collect();
    let t0 = Instant::now();
    let text = format!("<robot name='r'><link name='a'{attrs}/><skipped{attrs}/></robot>");
    assert_eq!(
        parse_urdf(&text, &ReadLimits::DEFAULT).unwrap().links.len(),
        1
    );
    // a hang guard only (a quadratic duplicate check took minutes here)
    assert!(t0.elapsed() < Duration::from_secs(20), "{:?}", t0.elapsed());
    let e = err("<robot name='r'><link name='a' name='b'/></robot>");
    assert!(e.contains("attribute name given twice"), "{e}");
}

fn temp_path(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("motioncore-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn only_regular_files_within_the_size_limit_are_read() {
    let p = temp_path("two_link.urdf");
    std::fs::write(&p, TWO_LINK).unwrap();
    assert_eq!(from_urdf_file(&p).unwrap().joint_names().len(), 2);
    // a file larger than the limit: refused from its metadata, nothing read (sparse file)
    let big = temp_path("big.urdf");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(ReadLimits::DEFAULT.max_bytes as u64 + 1).unwrap();
    let e = from_urdf_file(&big).unwrap_err().to_string();
    assert!(
        e.starts_with("path:") && e.contains("67108865 bytes") && e.contains("limit of 67108864"),
        "{e}"
    );
    // a directory
    let e = from_urdf_file(std::env::temp_dir())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("path:") && e.contains("directory"), "{e}");
    // not UTF-8
    let bin = temp_path("bin.urdf");
    std::fs::write(&bin, [b'<', 0xff, 0xfe, b'>']).unwrap();
    let e = from_urdf_file(&bin).unwrap_err().to_string();
    assert!(e.contains("UTF-8"), "{e}");
    let e = from_urdf_file(temp_path("missing.urdf"))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("path:"), "{e}");
    for q in [&p, &big, &bin] {
        std::fs::remove_file(q).unwrap();
    }
}

#[cfg(unix)]
#[test]
fn devices_and_fifos_are_refused_without_blocking() {
    // /dev/zero would be read until memory runs out
    let e = read_urdf_file("/dev/zero".as_ref(), &ReadLimits::DEFAULT)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not a regular file"), "{e}");
    // a FIFO without a writer would block `open` forever: refused before it is opened
    let fifo = temp_path("pipe.urdf");
    let _ = std::fs::remove_file(&fifo);
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        let (tx, rx) = std::sync::mpsc::channel();
        let f = fifo.clone();
        std::thread::spawn(move || {
            let _ = tx.send(from_urdf_file(&f).map(|_| ()));
        });
        let r = rx
            .recv_timeout(Duration::from_secs(10))
            .expect("from_urdf_file on a FIFO blocked");
        let e = r.unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
        std::fs::remove_file(&fifo).unwrap();
    }
}

#[test]
fn errors_are_invalid_or_unsupported() {
    let e = from_urdf_str("<robot name='x'><link").unwrap_err();
    assert!(
        matches!(e, Error::Invalid { .. }) && e.to_string().contains("malformed"),
        "{e}"
    );
    let e = from_urdf_str("<robot name='x'><link name='a'></robot>").unwrap_err();
    assert!(e.to_string().contains("malformed"), "{e}");
}
