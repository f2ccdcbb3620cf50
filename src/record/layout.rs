//! A Foxglove layout fitted to one recording: the panels of `tools/foxglove-layout.json`, with the
//! 3D panel's camera centred on the `/lambda3` grid and framing it, and `/lambda3` coloured over
//! the lambda3 range the run went through.
//!
//! Two steps, both pure (nothing is printed or written): [`fit`] reads what the layout needs from
//! the recording in one streaming pass, [`layout`] builds the layout JSON from that.
//!
//! The Foxglove layout keys used here (the app's own names): a panel's title is
//! `foxglovePanelTitle`; the 3D panel's camera looks at the display frame's origin plus
//! `targetOffset` (a `target` key is not read, so none is written) from `distance` away, straight
//! down (`phi` = 0); a Grid topic's colormap spans `minValue`..`maxValue` of its `colorField`.

use std::ops::ControlFlow;
use std::path::Path;

use serde_json::{json, Value};

use super::messages::{decode_grid, decode_stats, grid_rectangle, FIELD, FRAME_ID};
use super::reader::{read_skipping, Ending, Item, Provenance};
use super::{RecordError, TOPIC_GRID, TOPIC_IMAGE, TOPIC_STATS};

/// The camera's vertical field of view, degrees (Foxglove's default).
const FOVY_DEGREES: f64 = 45.0;
/// Camera distance over the grid's larger side. In the 3D panel's top-down view (`perspective`
/// false) the orthographic camera spans distance/2 either side of the target, so 1.5 shows the
/// larger side with a sixth of the view to spare each way (6 for the 4 x 4 default scene).
const FRAMING: f64 = 1.5;

/// What a layout is fitted to, read from one recording.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// Centre of the `/lambda3` grid in its frame ([`FRAME_ID`]), from its first message
    /// ([`grid_rectangle`] of its size and cell size).
    pub centre: [f64; 2],
    /// Size of the grid along x and y, the film's period [L1, L2].
    pub size: [f64; 2],
    /// lambda3 over the whole run: the least `min_lambda3` and the largest `max_lambda3` of the
    /// `/stats` messages.
    pub lambda3: [f64; 2],
    /// Output times read (messages on `/stats`).
    pub outputs: u64,
    /// How the read ended: a file without its footer is fitted to its complete chunks.
    pub ending: Ending,
}

/// Read the grid of the first `/lambda3` message and the lambda3 range of all `/stats` messages
/// of the recording at `path`. A recording without either is [`RecordError::Missing`], or
/// [`RecordError::Corrupt`] if it is damaged before the end; an MCAP file that is not a thinning
/// recording is [`RecordError::NotThinning`]; a message read that is not what its topic promises
/// is [`RecordError::Decode`] (later `/lambda3` messages are not read).
pub fn fit(path: &Path) -> Result<Fit, RecordError> {
    let mut rectangle = None;
    let mut lambda3: Option<[f64; 2]> = None;
    let mut outputs = 0;
    let mut bad = None;
    let mut provenance = Provenance::default();
    let ending = read_skipping(path, &[TOPIC_IMAGE], |item| {
        if let Err(e) = provenance.see(&item, path) {
            bad = Some(e);
            return ControlFlow::Break(());
        }
        let Item::Message { topic, log_time, data } = item else {
            return ControlFlow::Continue(());
        };
        let decoded = match topic {
            TOPIC_GRID if rectangle.is_none() => decode_grid(data)
                .map(|g| rectangle = Some(grid_rectangle(g.n, g.cell_size)))
                .map_err(|e| e.at(path, 0, log_time)),
            TOPIC_STATS => decode_stats(data)
                .map(|s| {
                    lambda3 = Some(match lambda3 {
                        Some([lo, hi]) => [lo.min(s.min_lambda3), hi.max(s.max_lambda3)],
                        None => [s.min_lambda3, s.max_lambda3],
                    });
                })
                .map_err(|e| e.at(path, outputs, log_time)),
            _ => Ok(()),
        };
        if topic == TOPIC_STATS {
            outputs += 1;
        }
        match decoded {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                bad = Some(e);
                ControlFlow::Break(())
            }
        }
    })?;
    if let Some(e) = bad {
        return Err(e);
    }
    if rectangle.is_none() || lambda3.is_none() {
        // what was not found may be in the damaged part
        ending.check(path, outputs)?;
    }
    let missing = |what: &str| RecordError::Missing {
        path: path.to_path_buf(),
        what: what.to_string(),
    };
    let (centre, size) = rectangle.ok_or_else(|| missing(&format!("message on {TOPIC_GRID}")))?;
    let lambda3 = lambda3.ok_or_else(|| missing(&format!("message on {TOPIC_STATS}")))?;
    Ok(Fit {
        centre,
        size,
        lambda3,
        outputs,
        ending,
    })
}

/// A plot line of a `/stats` field.
fn stats_path(field: &str, label: &str) -> Value {
    json!({
        "value": format!("{TOPIC_STATS}.{field}"),
        "enabled": true,
        "timestampMethod": "receiveTime",
        "label": label,
    })
}

/// The Foxglove layout of a recording fitted as `fit`: an Image panel on `/lambda3/image`, a 3D
/// panel on `/lambda3` seen from above (centred on the grid, framing it, turbo over
/// [`Fit::lambda3`]), a plot of E/E_c, min and max lambda3 and the amplitude, and a plot of the
/// energies. Import it in Foxglove with *Layouts*, *Import from file*.
pub fn layout(fit: &Fit) -> Value {
    let mut stats = plot_panel(
        "E/E_c and lambda3",
        &[
            ("e_over_ec", "E/E_c"),
            ("min_lambda3", "min lambda3"),
            ("max_lambda3", "max lambda3"),
            ("amplitude", "RMS amplitude"),
        ],
    );
    stats["minYValue"] = json!(0);
    let energy = plot_panel(
        "energy",
        &[
            ("energy", "energy (mean psi)"),
            ("energy_homogeneous", "homogeneous state"),
        ],
    );
    json!({
        "configById": {
            "Image!lambda3image": image_panel(),
            "3D!lambda3grid": grid_panel(fit),
            "Plot!stats": stats,
            "Plot!energy": energy
        },
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": { "speed": 1 },
        "layout": {
            "direction": "column",
            "splitPercentage": 62,
            "first": {
                "direction": "row",
                "splitPercentage": 50,
                "first": "Image!lambda3image",
                "second": "3D!lambda3grid"
            },
            "second": {
                "direction": "row",
                "splitPercentage": 55,
                "first": "Plot!stats",
                "second": "Plot!energy"
            }
        }
    })
}

/// The Image panel on `/lambda3/image` (the recorder's colours, viridis over a fixed range).
fn image_panel() -> Value {
    json!({
        "foxglovePanelTitle": "lambda3 (viridis, fixed range)",
        "imageMode": {
            "imageTopic": TOPIC_IMAGE,
            "synchronize": false,
            "rotation": 0,
            "flipHorizontal": false,
            "flipVertical": false
        },
        "topics": {},
        "layers": {},
        "transforms": {},
        "scene": {}
    })
}

/// The 3D panel on `/lambda3`: the camera straight above the grid's centre, framing it, the
/// field coloured turbo over [`Fit::lambda3`].
fn grid_panel(fit: &Fit) -> Value {
    let [cx, cy] = fit.centre;
    let distance = FRAMING * fit.size[0].max(fit.size[1]);
    let [lo, hi] = fit.lambda3;
    json!({
        "foxglovePanelTitle": "lambda3 grid (turbo, the run's range)",
        "cameraState": {
            "perspective": false,
            "distance": distance,
            "phi": 0,
            "thetaOffset": 0,
            "targetOffset": [cx, cy, 0.0],
            "targetOrientation": [0, 0, 0, 1],
            "fovy": FOVY_DEGREES,
            "near": 0.01,
            "far": 1000
        },
        "followMode": "follow-none",
        "followTf": FRAME_ID,
        "scene": {
            "backgroundColor": "#ffffff",
            "transforms": { "showLabel": false }
        },
        "transforms": {},
        "topics": {
            TOPIC_GRID: {
                "visible": true,
                "frameLocked": true,
                "colorField": FIELD,
                "colorMode": "colormap",
                "colorMap": "turbo",
                "minValue": lo,
                "maxValue": hi,
                "explicitAlpha": 1
            }
        },
        "layers": {}
    })
}

/// A Plot panel titled `title` of the `/stats` fields `lines` (field, label), against time.
fn plot_panel(title: &str, lines: &[(&str, &str)]) -> Value {
    let paths: Vec<Value> = lines.iter().map(|(field, label)| stats_path(field, label)).collect();
    json!({
        "foxglovePanelTitle": title,
        "paths": paths,
        "showXAxisLabels": true,
        "showYAxisLabels": true,
        "showLegend": true,
        "legendDisplay": "floating",
        "showPlotValuesInLegend": true,
        "isSynced": true,
        "xAxisVal": "timestamp"
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wide() -> Fit {
        Fit {
            centre: [4.0, 1.0],
            size: [8.0, 2.0],
            lambda3: [0.25, 1.3],
            outputs: 3,
            ending: Ending::Finished,
        }
    }

    #[test]
    fn the_camera_looks_at_the_grid_centre_and_frames_its_larger_side() {
        let v = layout(&wide());
        let camera = &v["configById"]["3D!lambda3grid"]["cameraState"];
        assert_eq!(camera["targetOffset"], json!([4.0, 1.0, 0.0]));
        assert!(camera.get("target").is_none());
        let distance = camera["distance"].as_f64().unwrap();
        // the top-down view is `distance` high (its camera is orthographic)
        assert!(
            distance > 8.0 && distance < 2.0 * 8.0,
            "view {distance} high for a side of 8"
        );
        let grid = &v["configById"]["3D!lambda3grid"]["topics"][TOPIC_GRID];
        assert_eq!(
            (grid["minValue"].as_f64(), grid["maxValue"].as_f64()),
            (Some(0.25), Some(1.3))
        );
    }

    #[test]
    fn every_panel_has_a_title_and_is_placed() {
        let v = layout(&wide());
        let panels = v["configById"].as_object().unwrap();
        for (id, config) in panels {
            assert!(
                config["foxglovePanelTitle"].as_str().is_some_and(|t| !t.is_empty()),
                "{id}"
            );
            assert!(config.get("title").is_none(), "{id}");
        }
        let text = v["layout"].to_string();
        assert!(panels.keys().all(|id| text.contains(&format!("\"{id}\""))), "{text}");
    }
}
