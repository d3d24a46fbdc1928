//! The model file: a safetensors file whose tensors are the model's numbers and whose metadata
//! holds a small JSON header.
//!
//! Safetensors is a plain, documented layout (a length, a JSON table of tensors, the raw
//! little-endian numbers) that other tools can open; every number is stored exactly, and
//! loading is a copy of the bytes into the model's vectors. The tensors are the arrays of
//! [`hpl_classify::Params`]: `classifier.*` (the fitted classifier), `cnn.*` (the glyph
//! network, when there is one) and `centroids.*` (the class-centroid histograms: `classes`,
//! one flag per class, and `x`, `y`, one row per class that has a centroid).
//!
//! The metadata key `hpl_model` holds the header, for example:
//!
//! ```json
//! {"format_version":3,"classifier":"forest","feature_count":227,"cnn":true,
//!  "unsure_below":0.6,"training":{"samples_per_class":[3993,3984,3978,3983,3975,3985],"seed":1},
//!  "checksum":"78c4c61f"}
//! ```
//!
//! A calibrated model also has `"temperature"` (see `Model::temperature`); without it the
//! classifier's probabilities are used as they are.
//!
//! `checksum` is the CRC-32 of the header text (with the checksum written as `00000000`)
//! followed by the tensor bytes, so that a damaged file is refused rather than read into a
//! model that reads photos wrong. Reading refuses, each with its own message: a file that is
//! not a model, a safetensors file without the header, another format version, a truncated or
//! damaged file, and a model for another feature count.

use crate::model::TrainingSummary;
use crate::{Model, ReadError};
use hpl_classify::cnn::CnnModel;
use hpl_classify::params::Values;
use hpl_classify::{ClassifierKind, FittedClassifier, ParamError, Params};
use hpl_core::SYMBOL_COUNT;
use hpl_features::{BINS, ClassCentroids, DensityHistograms};
use safetensors::{Dtype, SafeTensorError, SafeTensors, tensor::TensorView};
use serde::{Deserialize, Serialize};

/// Version of the file layout; bumped when an array or a header field changes meaning.
/// Format 2 was the JSON file of earlier builds.
pub const FORMAT_VERSION: u32 = 3;

/// The metadata key of the header.
const HEADER_KEY: &str = "hpl_model";

/// The checksum's digits while it is computed.
const CHECKSUM_PLACEHOLDER: &str = "00000000";

/// The header kept in the file's metadata.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    format_version: u32,
    /// [`ClassifierKind::name`].
    classifier: String,
    feature_count: usize,
    /// Whether `cnn.*` tensors are there.
    cnn: bool,
    unsure_below: f64,
    /// The calibration's temperature (see `Model::temperature`); absent means 1, no change.
    #[serde(default = "no_calibration", skip_serializing_if = "is_no_calibration")]
    temperature: f64,
    training: TrainingSummary,
    /// CRC-32, eight hex digits (see the module docs).
    checksum: String,
}

/// The temperature of a model whose confidences are the classifier's own.
fn no_calibration() -> f64 {
    1.0
}

/// Whether `t` leaves the classifier's confidences as they are (kept out of the header).
fn is_no_calibration(t: &f64) -> bool {
    *t == 1.0
}

/// The checksum field as it appears in the header text.
fn checksum_field(digits: &str) -> String {
    format!("\"checksum\":\"{digits}\"")
}

/// CRC-32 of the header text (checksum as placeholder) followed by the tensor bytes.
fn checksum(header_with_placeholder: &str, data: &[u8]) -> u32 {
    let mut h = crc32fast::Hasher::new();
    h.update(header_with_placeholder.as_bytes());
    h.update(data);
    h.finalize()
}

fn dtype_of(values: &Values) -> Dtype {
    match values {
        Values::F64(_) => Dtype::F64,
        Values::F32(_) => Dtype::F32,
        Values::U32(_) => Dtype::U32,
        Values::U16(_) => Dtype::U16,
    }
}

fn le_bytes(values: &Values) -> Vec<u8> {
    match values {
        Values::F64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
        Values::F32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
        Values::U32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
        Values::U16(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
    }
}

/// The values of a tensor, read from its little-endian bytes.
fn values_of(name: &str, view: &TensorView<'_>) -> Result<Values, String> {
    fn read<const N: usize, T>(bytes: &[u8], f: fn([u8; N]) -> T) -> Vec<T> {
        bytes
            .chunks_exact(N)
            .map(|c| f(c.try_into().expect("chunks of N")))
            .collect()
    }
    let bytes = view.data();
    Ok(match view.dtype() {
        Dtype::F64 => Values::F64(read(bytes, f64::from_le_bytes)),
        Dtype::F32 => Values::F32(read(bytes, f32::from_le_bytes)),
        Dtype::U32 => Values::U32(read(bytes, u32::from_le_bytes)),
        Dtype::U16 => Values::U16(read(bytes, u16::from_le_bytes)),
        other => {
            return Err(format!(
                "tensor `{name}` holds {other:?}, which models do not use"
            ));
        }
    })
}

/// Adds the centroid histograms as `centroids.classes`, `centroids.x` and `centroids.y`.
fn put_centroids(p: &mut Params, centroids: &ClassCentroids) {
    let flags: Vec<bool> = centroids.classes.iter().map(Option::is_some).collect();
    p.put_flags("centroids.classes", &flags);
    let present: Vec<&DensityHistograms> = centroids.classes.iter().flatten().collect();
    let rows = present.len();
    let x = present.iter().flat_map(|h| h.x.clone()).collect();
    let y = present.iter().flat_map(|h| h.y.clone()).collect();
    p.put_f64("centroids.x", vec![rows, BINS], x);
    p.put_f64("centroids.y", vec![rows, BINS], y);
}

fn take_centroids(p: &mut Params) -> Result<ClassCentroids, ParamError> {
    let flags: [bool; SYMBOL_COUNT] = p.take_flags("centroids.classes")?;
    let rows = flags.iter().filter(|&&f| f).count();
    let (_, x) = p.take_f64("centroids.x", &[Some(rows), Some(BINS)])?;
    let (_, y) = p.take_f64("centroids.y", &[Some(rows), Some(BINS)])?;
    let mut row = 0;
    let classes = flags
        .iter()
        .map(|&f| {
            f.then(|| {
                row += 1;
                DensityHistograms {
                    x: x[(row - 1) * BINS..row * BINS].to_vec(),
                    y: y[(row - 1) * BINS..row * BINS].to_vec(),
                }
            })
        })
        .collect();
    Ok(ClassCentroids { classes })
}

/// The model as the bytes of a model file.
pub(crate) fn write(model: &Model) -> Vec<u8> {
    let mut p = Params::new();
    model.classifier.put_params(&mut p, "classifier.");
    if let Some(cnn) = &model.cnn {
        cnn.put_params(&mut p, "cnn.");
    }
    put_centroids(&mut p, &model.centroids);
    let header = Header {
        format_version: FORMAT_VERSION,
        classifier: model.classifier.kind().name().to_string(),
        feature_count: model.feature_count,
        cnn: model.cnn.is_some(),
        unsure_below: model.unsure_below,
        temperature: model.temperature,
        training: model.training.clone(),
        checksum: CHECKSUM_PLACEHOLDER.to_string(),
    };
    let text = serde_json::to_string(&header).expect("a header serialises");
    let bytes: Vec<(String, Dtype, Vec<usize>, Vec<u8>)> = p
        .iter()
        .map(|(name, a)| {
            (
                name.to_string(),
                dtype_of(&a.values),
                a.shape.clone(),
                le_bytes(&a.values),
            )
        })
        .collect();
    let views = bytes.iter().map(|(name, dtype, shape, data)| {
        let view = TensorView::new(*dtype, shape.clone(), data).expect("sizes match shapes");
        (name.clone(), view)
    });
    let metadata = Some(
        [(HEADER_KEY.to_string(), text.clone())]
            .into_iter()
            .collect(),
    );
    let mut file = safetensors::serialize(views, metadata).expect("tensors serialise");
    // The checksum covers the tensor bytes as laid out, so it is filled in afterwards, in
    // place of its placeholder (same length: the layout does not move).
    let (n, _) = SafeTensors::read_metadata(&file).expect("just written");
    let sum = format!("{:08x}", checksum(&text, &file[8 + n..]));
    let escaped = checksum_field(CHECKSUM_PLACEHOLDER).replace('"', "\\\"");
    let at = find(&file[8..8 + n], escaped.as_bytes()).expect("the placeholder is in the header")
        + 8
        + escaped.len()
        - 2
        - CHECKSUM_PLACEHOLDER.len();
    file[at..at + CHECKSUM_PLACEHOLDER.len()].copy_from_slice(sum.as_bytes());
    file
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

/// Reads a model file's bytes; `origin` names them in errors.
pub(crate) fn read(bytes: &[u8], origin: &str) -> Result<Model, ReadError> {
    let bad = |reason: String| ReadError::Model {
        path: origin.to_string(),
        reason,
    };
    let (n, metadata) =
        SafeTensors::read_metadata(bytes).map_err(|e| bad(not_a_model(bytes, e)))?;
    let Some(text) = metadata.metadata().as_ref().and_then(|m| m.get(HEADER_KEY)) else {
        return Err(bad(
            "not an HPL model (a safetensors file without an HPL header); train one with `hpl train`"
                .into(),
        ));
    };
    // The version alone first, so that another format gets that message rather than a
    // complaint about its fields.
    #[derive(Deserialize)]
    struct Version {
        format_version: Option<u32>,
    }
    let version: Version =
        serde_json::from_str(text).map_err(|e| bad(format!("damaged model file (header: {e})")))?;
    match version.format_version {
        Some(FORMAT_VERSION) => {}
        Some(v) => {
            return Err(bad(format!(
                "model format {v} is not supported (this build reads format {FORMAT_VERSION}); retrain it"
            )));
        }
        None => {
            return Err(bad(
                "damaged model file (header without format_version)".into()
            ));
        }
    }
    let header: Header =
        serde_json::from_str(text).map_err(|e| bad(format!("damaged model file (header: {e})")))?;
    let data = &bytes[8 + n..];
    let placeholder = text.replacen(
        &checksum_field(&header.checksum),
        &checksum_field(CHECKSUM_PLACEHOLDER),
        1,
    );
    let stored = u32::from_str_radix(&header.checksum, 16).ok();
    if header.checksum.len() != 8 || stored != Some(checksum(&placeholder, data)) {
        return Err(bad(
            "damaged model file (its checksum does not match)".into()
        ));
    }
    if header.feature_count != hpl_features::FEATURE_COUNT {
        return Err(bad(format!(
            "model expects {} features but this build computes {}; retrain it",
            header.feature_count,
            hpl_features::FEATURE_COUNT
        )));
    }
    let kind: ClassifierKind = header
        .classifier
        .parse()
        .map_err(|e| bad(format!("damaged model file ({e})")))?;
    let tensors =
        SafeTensors::deserialize(bytes).map_err(|e| bad(format!("damaged model file ({e})")))?;
    let mut p = Params::new();
    for (name, view) in tensors.iter() {
        let values =
            values_of(name, &view).map_err(|e| bad(format!("damaged model file ({e})")))?;
        p.insert(name, view.shape().to_vec(), values);
    }
    let damaged = |e: ParamError| bad(format!("damaged model file ({e})"));
    let classifier =
        FittedClassifier::take_params(kind, header.feature_count, &mut p, "classifier.")
            .map_err(damaged)?;
    let cnn = if header.cnn {
        Some(CnnModel::take_params(&mut p, "cnn.").map_err(damaged)?)
    } else {
        None
    };
    let centroids = take_centroids(&mut p).map_err(damaged)?;
    p.finish().map_err(damaged)?;
    if !(0.0..=1.0).contains(&header.unsure_below) {
        return Err(bad(format!(
            "damaged model file (unsure threshold {} is not a probability)",
            header.unsure_below
        )));
    }
    if !(header.temperature.is_finite() && header.temperature > 0.0) {
        return Err(bad(format!(
            "damaged model file (temperature {} is not a positive number)",
            header.temperature
        )));
    }
    Ok(Model {
        feature_count: header.feature_count,
        centroids,
        classifier,
        cnn,
        unsure_below: header.unsure_below,
        temperature: header.temperature,
        training: header.training,
    })
}

/// Why bytes that safetensors cannot open are no model: an earlier build's JSON model, a cut
/// file, or something else.
fn not_a_model(bytes: &[u8], e: SafeTensorError) -> String {
    if bytes.first() == Some(&b'{') {
        #[derive(Deserialize)]
        struct Version {
            format_version: u64,
        }
        if let Ok(v) = serde_json::from_slice::<Version>(bytes) {
            return format!(
                "a JSON model of an earlier build (format {}); this build reads format \
                 {FORMAT_VERSION} files: retrain it with `hpl train`",
                v.format_version
            );
        }
    }
    match e {
        SafeTensorError::InvalidHeaderLength | SafeTensorError::MetadataIncompleteBuffer => {
            format!("truncated or damaged model file ({e})")
        }
        _ => format!("not a model file ({e})"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::tests::tiny_model;

    fn header_text(file: &[u8]) -> String {
        let (_, m) = SafeTensors::read_metadata(file).unwrap();
        m.metadata().as_ref().unwrap()[HEADER_KEY].clone()
    }

    #[test]
    fn a_model_comes_back_exactly() {
        let model = tiny_model();
        let file = write(&model);
        assert_eq!(write(&model), file, "the same model, the same bytes");
        let back = read(&file, "m").unwrap();
        assert_eq!(back.kind(), ClassifierKind::DecisionTree);
        assert_eq!(back.training, model.training);
        assert_eq!(back.unsure_below.to_bits(), model.unsure_below.to_bits());
        assert_eq!(back.centroids, model.centroids);
        for v in [0.5, 2.1] {
            let probe = vec![v; hpl_features::FEATURE_COUNT];
            assert_eq!(
                back.classifier.predict_proba(&probe),
                model.classifier.predict_proba(&probe)
            );
        }
        let text = header_text(&file);
        assert!(
            text.starts_with("{\"format_version\":3,\"classifier\":\"tree\""),
            "{text}"
        );
        // Uncalibrated, the header is as before; calibrated, the temperature comes back.
        assert!(!text.contains("temperature"), "{text}");
        assert_eq!(back.temperature, 1.0);
        let mut calibrated = tiny_model();
        calibrated.temperature = 0.52;
        let back = read(&write(&calibrated), "m").unwrap();
        assert_eq!(back.temperature.to_bits(), 0.52f64.to_bits());
    }

    #[test]
    fn a_temperature_that_is_not_positive_is_refused() {
        for t in [0.0, -1.0] {
            let mut model = tiny_model();
            model.temperature = t;
            let e = read(&write(&model), "m").unwrap_err().to_string();
            assert!(e.contains("temperature"), "{t}: {e}");
        }
    }

    #[test]
    fn damaged_foreign_truncated_and_other_files_are_refused_with_a_reason() {
        let good = write(&tiny_model());
        let err = |bytes: &[u8]| read(bytes, "m").unwrap_err().to_string();
        // Not a model at all.
        assert!(err(b"garbage!garbage").contains("not a model file"));
        assert!(err(b"").contains("not a model file"));
        // An earlier build's JSON model.
        let e = err(br#"{"format_version": 2, "feature_count": 227}"#);
        assert!(
            e.contains("JSON model of an earlier build (format 2)") && e.contains("retrain"),
            "{e}"
        );
        // A safetensors file of another program.
        let foreign = safetensors::serialize(
            [(
                "w",
                TensorView::new(Dtype::F32, vec![2], &[0u8; 8]).unwrap(),
            )],
            None,
        )
        .unwrap();
        assert!(err(&foreign).contains("not an HPL model"));
        // Cut short, in the tensors and in the header.
        for len in [good.len() - 1, good.len() / 2, 40] {
            let e = err(&good[..len]);
            assert!(e.contains("truncated or damaged"), "{len}: {e}");
        }
        // One bit flipped in a tensor, and a digit changed in the header.
        let mut flipped = good.clone();
        *flipped.last_mut().unwrap() ^= 0x10;
        assert!(err(&flipped).contains("checksum does not match"));
        let text = header_text(&good);
        let mut edited = good.clone();
        let at = find(&edited, b"0.6").unwrap();
        edited[at + 2] = b'7';
        assert!(err(&edited).contains("checksum does not match"), "{text}");
        // Another format version.
        let mut newer = good.clone();
        let at = find(&newer, b"format_version\\\":3").unwrap();
        newer[at + "format_version\\\":".len()] = b'9';
        let e = err(&newer);
        assert!(
            e.contains("model format 9 is not supported") && e.contains("retrain"),
            "{e}"
        );
    }

    #[test]
    fn a_model_for_another_feature_count_is_refused() {
        let mut model = tiny_model();
        model.feature_count = 3;
        let e = read(&write(&model), "m").unwrap_err().to_string();
        assert!(
            e.contains("expects 3 features") && e.contains("retrain"),
            "{e}"
        );
    }

    #[test]
    fn the_shipped_file_is_the_current_format() {
        let text = header_text(include_bytes!("../../../models/default.safetensors"));
        let header: Header = serde_json::from_str(&text).unwrap();
        assert_eq!(header.format_version, FORMAT_VERSION);
        assert_eq!((header.classifier.as_str(), header.cnn), ("forest", true));
    }
}
