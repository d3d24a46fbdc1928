//! One-off conversion of the format-2 JSON model into the binary model file:
//! `cargo run --release -p hpl-reader --example convert_json_model -- models/default.json models/default.safetensors`
//!
//! The JSON is parsed by serde_json into the types the JSON loader used (f64 thresholds and
//! centroids, f32 weights and leaf totals), so the numbers are those every earlier reading
//! was made with; after writing, the file is read back and every number compared to the bit.
use hpl_classify::cnn::CnnModel;
use hpl_classify::params::Values;
use hpl_classify::{ClassifierKind, FittedClassifier, Params};
use hpl_features::{ClassCentroids, DensityHistograms};
use hpl_reader::{Model, TrainingSummary};
use serde::Deserialize;

#[derive(Deserialize)]
struct OldModel {
    format_version: u32,
    feature_count: usize,
    centroids: OldCentroids,
    classifier: OldClassifier,
    cnn: OldCnn,
    unsure_below: f64,
    training: TrainingSummary,
}

#[derive(Deserialize)]
struct OldCentroids {
    classes: Vec<Option<OldHistograms>>,
}

#[derive(Deserialize)]
struct OldHistograms {
    x: Vec<f64>,
    y: Vec<f64>,
}

#[derive(Deserialize)]
struct OldClassifier {
    kind: String,
    n_features: usize,
    present: [bool; 6],
    model: OldForestModel,
}

#[derive(Deserialize)]
struct OldForestModel {
    random_forest: OldForest,
}

#[derive(Deserialize)]
struct OldForest {
    trees: Vec<OldTree>,
}

#[derive(Deserialize)]
struct OldTree {
    feature: Vec<i32>,
    threshold: Vec<f64>,
    left: Vec<u32>,
    right: Vec<u32>,
    leaves: Vec<[f32; 6]>,
}

#[derive(Deserialize)]
struct OldCnn {
    convs: Vec<OldConv>,
    dense: Vec<OldDense>,
    present: [bool; 6],
}

#[derive(Deserialize)]
struct OldConv {
    channels_in: usize,
    channels_out: usize,
    weights: Vec<f32>,
    bias: Vec<f32>,
}

#[derive(Deserialize)]
struct OldDense {
    fan_in: usize,
    fan_out: usize,
    weights: Vec<f32>,
    bias: Vec<f32>,
}

/// The forest in the stored layout, checking that the JSON's trees are in depth-first order
/// (a split's left child right after it, leaves numbered in that order), which the new layout
/// leaves implicit.
fn forest_params(trees: &[OldTree], p: &mut Params) {
    let (mut nodes, mut feature, mut threshold, mut right, mut leaves) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (k, t) in trees.iter().enumerate() {
        nodes.push(t.feature.len() as u32);
        let mut leaf = 0u32;
        for i in 0..t.feature.len() {
            if t.feature[i] < 0 {
                assert_eq!(t.left[i], leaf, "tree {k} node {i}: leaves out of order");
                leaf += 1;
                feature.push(u16::MAX);
            } else {
                assert_eq!(
                    t.left[i] as usize,
                    i + 1,
                    "tree {k} node {i}: not depth-first"
                );
                feature.push(u16::try_from(t.feature[i]).expect("a feature index"));
                threshold.push(t.threshold[i]);
                right.push(t.right[i]);
            }
        }
        assert_eq!(leaf as usize, t.leaves.len());
        leaves.extend(t.leaves.iter().flatten().copied());
    }
    let (n, s, l) = (feature.len(), threshold.len(), leaves.len() / 6);
    p.put_u32("classifier.trees.nodes", vec![trees.len()], nodes);
    p.put_u16("classifier.trees.feature", vec![n], feature);
    p.put_f64("classifier.trees.threshold", vec![s], threshold);
    p.put_u32("classifier.trees.right", vec![s], right);
    p.put_f32("classifier.trees.leaves", vec![l, 6], leaves);
}

fn bits(v: &Values) -> Vec<u64> {
    match v {
        Values::F64(v) => v.iter().map(|x| x.to_bits()).collect(),
        Values::F32(v) => v.iter().map(|x| x.to_bits() as u64).collect(),
        Values::U32(v) => v.iter().map(|&x| x as u64).collect(),
        Values::U16(v) => v.iter().map(|&x| x as u64).collect(),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [input, output] = &args[..] else {
        panic!("usage: convert_json_model IN.json OUT.safetensors");
    };
    let text = std::fs::read_to_string(input).expect("read the JSON model");
    let old: OldModel = serde_json::from_str(&text).expect("a format-2 JSON model");
    assert_eq!(old.format_version, 2);
    assert_eq!(old.classifier.kind, "RandomForest");
    assert_eq!(old.feature_count, hpl_features::FEATURE_COUNT);
    assert_eq!(old.classifier.n_features, old.feature_count);

    let mut p = Params::new();
    p.put_flags("classifier.classes_present", &old.classifier.present);
    forest_params(&old.classifier.model.random_forest.trees, &mut p);
    p.put_flags("cnn.classes_present", &old.cnn.present);
    for (k, c) in old.cnn.convs.iter().enumerate() {
        let shape = vec![c.channels_out, c.channels_in, 3, 3];
        p.put_f32(format!("cnn.conv{k}.weights"), shape, c.weights.clone());
        p.put_f32(
            format!("cnn.conv{k}.bias"),
            vec![c.channels_out],
            c.bias.clone(),
        );
    }
    for (k, d) in old.cnn.dense.iter().enumerate() {
        let shape = vec![d.fan_in, d.fan_out];
        p.put_f32(format!("cnn.dense{k}.weights"), shape, d.weights.clone());
        p.put_f32(
            format!("cnn.dense{k}.bias"),
            vec![d.fan_out],
            d.bias.clone(),
        );
    }
    let expected = p.clone();

    let classifier = FittedClassifier::take_params(
        ClassifierKind::RandomForest,
        old.feature_count,
        &mut p,
        "classifier.",
    )
    .expect("the forest");
    let cnn = CnnModel::take_params(&mut p, "cnn.").expect("the network");
    assert!(p.is_empty());
    let centroids = ClassCentroids {
        classes: old
            .centroids
            .classes
            .into_iter()
            .map(|c| c.map(|h| DensityHistograms { x: h.x, y: h.y }))
            .collect(),
    };
    let mut model = Model::new(centroids.clone(), classifier, old.training).with_cnn(cnn);
    model.unsure_below = old.unsure_below;
    model
        .save(std::path::Path::new(output))
        .expect("write the model file");

    // Read back and compare every number, to the bit.
    let back = Model::load(std::path::Path::new(output)).expect("the new file loads");
    let mut q = Params::new();
    back.classifier.put_params(&mut q, "classifier.");
    back.cnn
        .as_ref()
        .expect("a network")
        .put_params(&mut q, "cnn.");
    assert_eq!(q.len(), expected.len());
    let mut values = 0;
    for ((a, x), (b, y)) in expected.iter().zip(q.iter()) {
        assert_eq!(a, b);
        assert_eq!(x.shape, y.shape, "{a}");
        assert_eq!(bits(&x.values), bits(&y.values), "{a} differs");
        values += x.values.len();
    }
    let hist_bits = |c: &ClassCentroids| -> Vec<u64> {
        c.classes
            .iter()
            .flatten()
            .flat_map(|h| h.x.iter().chain(&h.y).map(|v| v.to_bits()))
            .collect()
    };
    assert_eq!(hist_bits(&back.centroids), hist_bits(&centroids));
    assert_eq!(back.unsure_below.to_bits(), old.unsure_below.to_bits());
    println!(
        "{output}: {} bytes, {values} numbers of {} arrays and the centroids identical to the JSON's",
        std::fs::metadata(output).expect("written").len(),
        expected.len()
    );
}
