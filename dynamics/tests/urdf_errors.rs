//! A bad URDF never panics the parser: a corpus of broken URDFs (each a typed error naming the
//! joint or link), mutated real URDFs and random bytes, a huge tree.

use dynamics::{BuildOptions, Model};
use nalgebra::DVector;
use proptest::prelude::*;
use std::path::PathBuf;

fn corpus() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad_urdf")
}

#[test]
fn every_broken_urdf_in_the_corpus_is_a_clear_error() {
    let manifest = std::fs::read_to_string(corpus().join("EXPECTED.tsv")).unwrap();
    let mut n = 0;
    for line in manifest
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
    {
        let (file, expected) = line.split_once('\t').unwrap();
        let text = std::fs::read_to_string(corpus().join(file)).unwrap();
        for floating in [false, true] {
            let err = Model::from_urdf_str(
                &text,
                BuildOptions {
                    floating_base: floating,
                },
            )
            .expect_err(file);
            assert!(
                err.to_string().contains(expected),
                "{file}: '{err}' does not contain '{expected}'"
            );
        }
        n += 1;
    }
    assert!(n >= 15);
}

#[test]
fn a_missing_file_names_the_path() {
    let err = Model::from_urdf_file("/nonexistent/robot.urdf", false).unwrap_err();
    assert!(err.to_string().contains("/nonexistent/robot.urdf"));
}

/// Mutations of a real URDF's text.
#[derive(Clone, Debug)]
enum Mutation {
    /// Remove the k-th element that starts with `<tag`.
    Drop(&'static str, usize),
    /// Replace the k-th number in the file with this value.
    Number(usize, &'static str),
    /// Point the k-th `<parent link=` at the link named by the j-th `<link name=`.
    Reparent(usize, usize),
    /// Truncate the text at this fraction.
    Truncate(f64),
}

fn mutate(text: &str, m: &Mutation) -> String {
    match m {
        Mutation::Drop(tag, k) => {
            let starts: Vec<usize> = text
                .match_indices(&format!("<{tag}"))
                .map(|(i, _)| i)
                .collect();
            if starts.is_empty() {
                return text.to_string();
            }
            let s = starts[k % starts.len()];
            let close = format!("</{tag}>");
            let end = match (text[s..].find(&close), text[s..].find("/>")) {
                (Some(_), Some(e)) if e < text[s..].find('>').unwrap_or(usize::MAX) + 1 => {
                    s + e + 2
                }
                (Some(c), _) => s + c + close.len(),
                (None, Some(e)) => s + e + 2,
                _ => text.len(),
            };
            format!("{}{}", &text[..s], &text[end.min(text.len())..])
        }
        Mutation::Number(k, value) => {
            let mut count = 0;
            let mut out = String::with_capacity(text.len());
            let mut rest = text;
            while let Some(i) = rest.find("=\"") {
                out.push_str(&rest[..i + 2]);
                rest = &rest[i + 2..];
                let end = rest.find('"').unwrap_or(rest.len());
                let field = &rest[..end];
                if field.parse::<f64>().is_ok()
                    || field.split_whitespace().all(|t| t.parse::<f64>().is_ok())
                        && !field.is_empty()
                {
                    if count == *k {
                        out.push_str(value);
                    } else {
                        out.push_str(field);
                    }
                    count += 1;
                } else {
                    out.push_str(field);
                }
                rest = &rest[end..];
            }
            out.push_str(rest);
            out
        }
        Mutation::Reparent(k, j) => {
            let links: Vec<&str> = text
                .match_indices("<link name=\"")
                .map(|(i, _)| {
                    let s = &text[i + 12..];
                    &s[..s.find('"').unwrap_or(0)]
                })
                .collect();
            let parents: Vec<usize> = text
                .match_indices("<parent link=\"")
                .map(|(i, _)| i + 14)
                .collect();
            if links.is_empty() || parents.is_empty() {
                return text.to_string();
            }
            let p = parents[k % parents.len()];
            let end = p + text[p..].find('"').unwrap_or(0);
            format!("{}{}{}", &text[..p], links[j % links.len()], &text[end..])
        }
        Mutation::Truncate(f) => {
            let mut cut = ((text.len() as f64) * f) as usize;
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_string()
        }
    }
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (
            prop::sample::select(vec![
                "link", "joint", "inertial", "mass", "inertia", "origin", "axis", "limit",
                "parent", "child"
            ]),
            0usize..200
        )
            .prop_map(|(t, k)| Mutation::Drop(t, k)),
        (
            0usize..2000,
            prop::sample::select(vec![
                "nan", "-1", "inf", "-inf", "1e308", "0", "x", "", "1 2"
            ])
        )
            .prop_map(|(k, v)| Mutation::Number(k, v)),
        (0usize..100, 0usize..100).prop_map(|(k, j)| Mutation::Reparent(k, j)),
        (0.0f64..1.0).prop_map(Mutation::Truncate),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 150, .. ProptestConfig::default() })]

    /// Any mutation of a real URDF either builds a model whose dynamics run, or is a typed error.
    #[test]
    fn mutated_real_urdfs_never_panic(robot in prop::sample::select(robots::CONFORMANCE_ROBOTS.to_vec()), muts in prop::collection::vec(mutation(), 1..4), floating: bool) {
        let mut text = std::fs::read_to_string(robots::robot_file(robot, "urdf")).unwrap();
        for m in &muts {
            text = mutate(&text, m);
        }
        if let Ok(model) = Model::from_urdf_str(&text, BuildOptions { floating_base: floating }) {
            let mut data = dynamics::Data::new(&model);
            let q = dynamics::neutral(&model);
            let v = DVector::zeros(model.nv);
            let _ = dynamics::rnea(&model, &mut data, q.as_slice(), v.as_slice(), v.as_slice(), None);
            let _ = dynamics::crba(&model, &mut data, q.as_slice());
            let _ = dynamics::aba(&model, &mut data, q.as_slice(), v.as_slice(), v.as_slice(), None);
        }
    }

    /// Arbitrary bytes never panic the parser.
    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = Model::from_urdf_str(&text, BuildOptions::default());
        let wrapped = format!("<robot name=\"r\">{text}</robot>");
        let _ = Model::from_urdf_str(&wrapped, BuildOptions::default());
    }
}

#[test]
fn a_huge_tree_builds_without_overflowing_the_stack() {
    // A 20 000-link chain: the builder visits iteratively.
    let n = 20_000;
    let mut s = String::from("<robot name=\"chain\">");
    for k in 0..n {
        s.push_str(&format!("<link name=\"l{k}\"><inertial><mass value=\"0.1\"/><inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" izz=\"0.001\"/></inertial></link>"));
        if k > 0 {
            s.push_str(&format!("<joint name=\"j{k}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{k}\"/><origin xyz=\"0 0 0.01\"/><axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>", k - 1));
        }
    }
    s.push_str("</robot>");
    let m = Model::from_urdf_str(&s, BuildOptions::default()).unwrap();
    assert_eq!(m.nv, n - 1);
}

/// iCub's vendor URDF writes `<texture />` without a filename in every material (urdfdom, and so
/// Pinocchio, accepts it; urdf-rs does not): such textures are dropped, a named one is kept, and
/// the model is the one without them.
#[test]
fn a_material_texture_without_a_filename_is_ignored() {
    let link = |name: &str, material: &str| {
        format!(
            "<link name=\"{name}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial>\
             <visual><geometry><box size=\"0.1 0.1 0.1\"/></geometry>{material}</visual></link>"
        )
    };
    let joint = "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>";
    let robot = |ma: &str, mb: &str| {
        format!(
            "<robot name=\"r\">{}{}{joint}</robot>",
            link("a", ma),
            link("b", mb)
        )
    };
    let plain = robot("", "");
    let textured = robot(
        "<material name=\"m\"><texture /><color rgba=\"0 0 0 1\"/></material>",
        "<material name=\"n\"><texture></texture><texture filename=\"skin.png\"/></material>",
    );
    let a = Model::from_urdf_str(&plain, BuildOptions::default()).unwrap();
    let b = Model::from_urdf_str(&textured, BuildOptions::default()).unwrap();
    assert_eq!((a.nq, a.nv, a.njoints()), (b.nq, b.nv, b.njoints()));
    assert_eq!(a.total_mass(), b.total_mass());
    let parsed = dynamics::parsers::urdf::read(&textured).unwrap();
    let textures: Vec<_> = parsed
        .links
        .iter()
        .flat_map(|l| &l.visual)
        .filter_map(|v| v.material.as_ref()?.texture.as_ref())
        .map(|t| t.filename.clone())
        .collect();
    assert_eq!(textures, vec!["skin.png".to_string()]);
}

/// A point mass written with a rounding-level product of inertia (iCub's ankle links: 0.2675 kg, all
/// zeros but ixz = 1.35525e-20) is a point mass; a product of inertia that makes the tensor truly
/// indefinite (ixz = 1e-3 on zeros: eigenvalues ±1e-3) is still an error.
#[test]
fn a_point_mass_with_a_rounding_level_product_of_inertia_is_accepted() {
    let urdf = |ixz: &str| {
        format!(
            "<robot name=\"r\"><link name=\"a\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\
             <link name=\"b\"><inertial><mass value=\"0.2675\"/><origin xyz=\"0.008 0 0.0553\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"{ixz}\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial></link>\
             <joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>"
        )
    };
    let m = Model::from_urdf_str(&urdf("1.35525e-20"), BuildOptions::default()).unwrap();
    // The root link is fixed to the world; the moving body is the point mass.
    assert!((m.total_mass() - 0.2675).abs() < 1e-12);
    let err = Model::from_urdf_str(&urdf("1e-3"), BuildOptions::default()).unwrap_err();
    assert!(
        err.to_string().contains("not positive semi-definite"),
        "{err}"
    );
}
