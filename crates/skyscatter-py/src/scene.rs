//! `skyscatter.Scene`: a scene document (a preset, a TOML text or file) and the edits made to
//! it, with the CLI's semantics.
//!
//! The TOML document is the source of truth, as on the command line: `set` is `--set`
//! (`apply_override` on the document), and the sun and aerosol settings are written into the
//! document as the fields they stand for. The parsed `Scene` is rebuilt from it after every edit,
//! so an edit that does not parse is refused at once (and leaves the scene as it was), and
//! `to_toml` gives back a document that loads into the same scene.

use crate::to_py;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};
use skyscatter::scene::apply_override;
use skyscatter::solar_position::sun_elevation_azimuth;
use skyscatter::{presets, Error, Scene};
use std::path::PathBuf;

/// A scene: bodies, atmospheres, suns, camera and render settings (schema in the README).
///
/// Make one with `Scene.preset(name)`, `Scene.from_toml(text)` or `Scene.load(path)`; change it
/// with `set(path, value)` (the CLI's `--set`), `set_sun(...)` and
/// `set_aerosol_optical_depth(tau)`. Lengths are in metres and angles in degrees, as each key's
/// suffix says.
#[pyclass(name = "Scene", module = "skyscatter")]
#[derive(Clone)]
pub struct PyScene {
    doc: toml::Value,
    origin: String,
    scene: Scene,
    /// The last body of `bodies` is the Moon a date and a place put there (`set_sun`), which
    /// the next date replaces.
    dated_moon: bool,
}

impl PyScene {
    fn from_doc(doc: toml::Value, origin: String) -> Result<Self, Error> {
        let scene = Scene::from_value(doc.clone(), &origin)?;
        Ok(Self { doc, origin, scene, dated_moon: false })
    }

    /// The parsed scene, before `validate` (as `load_scene` returns it to the CLI's commands).
    pub fn scene(&self) -> Scene {
        self.scene.clone()
    }

    /// Change the document; kept only if the result still parses as a scene.
    fn edit(&mut self, change: impl FnOnce(&mut toml::Value) -> Result<(), Error>) -> Result<(), Error> {
        let mut doc = self.doc.clone();
        change(&mut doc)?;
        let dated_moon = self.dated_moon;
        *self = Self::from_doc(doc, self.origin.clone())?;
        self.dated_moon = dated_moon;
        Ok(())
    }
}

#[pymethods]
impl PyScene {
    /// An embedded preset by name (`skyscatter.presets()` lists them).
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        let doc = presets::document(name).map_err(to_py)?;
        Self::from_doc(doc, format!("preset {name}")).map_err(to_py)
    }

    /// A scene from TOML text; `origin` names it in error messages (`origin:line:column: …`).
    #[staticmethod]
    #[pyo3(signature = (text, origin = "<string>"))]
    fn from_toml(text: &str, origin: &str) -> PyResult<Self> {
        // Parsing the text as a scene first gives errors with a line and a column.
        Scene::from_toml(text, origin).map_err(to_py)?;
        let doc: toml::Value = text.parse().map_err(|e: toml::de::Error| to_py(Error::Parse(e.to_string())))?;
        Self::from_doc(doc, origin.to_string()).map_err(to_py)
    }

    /// A scene from a TOML file.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path)
            .map_err(|e| to_py(Error::Io { path: path.display().to_string(), source: e }))?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Override a field by dotted path, as the CLI's `--set`: `set("bodies[0].albedo", [0.1, 0.1,
    /// 0.1])`, `set("camera.width", 640)`, `set("render.multiple_scattering", "none")`, or one
    /// `"path=value"` string with a TOML value (`set("camera.width=640")`). Python values map to
    /// TOML: bool, int, float, str, sequences (lists, tuples, 1-D arrays) and dicts.
    #[pyo3(signature = (path, value = None))]
    fn set(&mut self, path: &str, value: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let assignment = match value {
            None => path.to_string(),
            Some(v) => format!("{path}={}", toml_from_python(path, v)?),
        };
        self.edit(|doc| apply_override(doc, &assignment))
            .map_err(|e| match e {
                // The schema's message ("invalid type: string, expected u32") does not say which
                // field; the assignment does.
                Error::Parse(message) => {
                    let (field, value) = assignment.split_once('=').unwrap_or((&assignment, ""));
                    Error::invalid(field, value, format!("a value the scene schema accepts here ({message})"))
                }
                other => other,
            })
            .map_err(to_py)
    }

    /// Place the first sun by its elevation and compass azimuth (degrees clockwise from north)
    /// above the observer, or by a date and a place: `time` (RFC 3339, e.g.
    /// `"2024-06-21T12:00:00+02:00"`), `latitude` (degrees north) and `longitude` (degrees east).
    /// As the CLI's `--sun-elevation`/`--sun-azimuth` and `--time`/`--latitude`/`--longitude`:
    /// it replaces a `direction` or `position_m` the sun had; a value not given is kept. A date
    /// and a place also add that Moon to an Earth scene without one (unless `observer.moon` is
    /// false), as a body and so as a light.
    #[pyo3(signature = (elevation_deg = None, azimuth_deg = None, *, time = None, latitude = None, longitude = None))]
    fn set_sun(
        &mut self,
        elevation_deg: Option<f64>,
        azimuth_deg: Option<f64>,
        time: Option<&str>,
        latitude: Option<f64>,
        longitude: Option<f64>,
    ) -> PyResult<()> {
        let angles = match (time, latitude, longitude) {
            (None, None, None) => (elevation_deg, azimuth_deg),
            (Some(t), Some(lat), Some(lon)) => {
                if elevation_deg.is_some() || azimuth_deg.is_some() {
                    return Err(to_py(Error::invalid(
                        "time",
                        t,
                        "either time, latitude and longitude or elevation_deg/azimuth_deg, not both",
                    )));
                }
                let (e, az) = sun_elevation_azimuth(t, lat, lon).map_err(to_py)?;
                (Some(e), Some(az))
            }
            _ => {
                return Err(to_py(Error::invalid(
                    "time/latitude/longitude",
                    format!("{time:?}/{latitude:?}/{longitude:?}"),
                    "all three together",
                )))
            }
        };
        if angles == (None, None) {
            return Ok(());
        }
        // A date and a place bring that Moon into an Earth scene, as `--time` does, in place of
        // the one an earlier date brought.
        let dated = time.is_some();
        let replaced = dated && self.dated_moon && self.scene.bodies.last().is_some_and(|b| b.name == "moon");
        let moon = match (time, latitude, longitude) {
            (Some(t), Some(lat), Some(lon)) => {
                let mut scene = self.scene.clone();
                if replaced {
                    scene.bodies.pop();
                }
                skyscatter::solar_position::add_the_moon(&mut scene, t, lat, lon)
                    .map_err(to_py)?
                    .then(|| scene.bodies.pop())
                    .flatten()
            }
            _ => None,
        };
        self.edit(|doc| {
            let bodies = doc
                .get_mut("bodies")
                .and_then(|b| b.as_array_mut())
                .ok_or_else(|| Error::invalid("bodies", "[]", "the scene's bodies"))?;
            if replaced {
                bodies.pop();
            }
            if let Some(body) = &moon {
                bodies.push(toml::Value::try_from(body).map_err(|e| Error::Parse(e.to_string()))?);
            }
            let sun = doc
                .get_mut("suns")
                .and_then(|s| s.as_array_mut())
                .and_then(|s| s.first_mut())
                .and_then(|s| s.as_table_mut())
                .ok_or_else(|| Error::invalid("suns", "[]", "at least one sun"))?;
            sun.remove("direction");
            sun.remove("position_m");
            if let Some(e) = angles.0 {
                sun.insert("elevation_deg".into(), toml::Value::Float(e));
            }
            if let Some(az) = angles.1 {
                sun.insert("azimuth_deg".into(), toml::Value::Float(az));
            }
            Ok(())
        })
        .map_err(to_py)?;
        if dated {
            self.dated_moon = moon.is_some();
        }
        Ok(())
    }

    /// Set the vertical optical depth at 550 nm of the scene's aerosol (the first constituent
    /// with a Henyey–Greenstein or Cornette–Shanks phase, in every atmosphere), 0–100, keeping
    /// its single-scattering albedo, phase and Ångström law: the CLI's `--aerosol-optical-depth`,
    /// written as each aerosol's `optical_depth_550nm` field.
    fn set_aerosol_optical_depth(&mut self, tau: f64) -> PyResult<()> {
        // The core's check: the range, and that there is an aerosol at all.
        self.scene.clone().set_aerosol_optical_depth(tau, "aerosol_optical_depth").map_err(to_py)?;
        let aerosols: Vec<(usize, usize)> = self
            .scene
            .bodies
            .iter()
            .enumerate()
            .filter_map(|(i, b)| b.atmosphere.as_ref().and_then(|a| a.aerosol_index()).map(|k| (i, k)))
            .collect();
        self.edit(|doc| {
            for (i, k) in aerosols {
                let value = toml::Value::Float(tau);
                apply_override(doc, &format!("bodies[{i}].atmosphere.constituents[{k}].optical_depth_550nm={value}"))?;
            }
            Ok(())
        })
        .map_err(to_py)
    }

    /// Check every field; raises `ValueError` naming the first bad one. `render` and `radiance`
    /// check too.
    fn validate(&self) -> PyResult<()> {
        self.scene.validate().map_err(to_py)
    }

    /// The scene document as TOML: loads (`Scene.from_toml`) into the same scene.
    fn to_toml(&self) -> String {
        toml::to_string(&self.doc).unwrap_or_default()
    }

    /// A copy to change independently.
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyDict>) -> Self {
        self.clone()
    }

    /// Pickled as its document, so scenes travel to other processes (Dask, multiprocessing).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String, String))> {
        let this = slf.borrow();
        let from_toml = slf.get_type().getattr("from_toml")?;
        Ok((from_toml, (this.to_toml(), this.origin.clone())))
    }

    fn __repr__(&self) -> String {
        format!("Scene({:?} from {})", self.scene.name, self.origin)
    }

    /// The scene's `name`.
    #[getter]
    fn name(&self) -> String {
        self.scene.name.clone()
    }

    /// The scene's `description`.
    #[getter]
    fn description(&self) -> String {
        self.scene.description.clone()
    }

    /// The channel wavelengths (nm) of three-channel results.
    #[getter]
    fn wavelengths_nm(&self) -> Vec<f64> {
        self.scene.wavelengths_nm.to_vec()
    }

    /// The first sun's irradiance per channel, normal to the beam at the top of the atmosphere.
    /// units: W m⁻² nm⁻¹ (the `radiance` function's results are per unit of it).
    #[getter]
    fn sun_irradiance(&self) -> Option<Vec<f64>> {
        self.scene.suns.first().map(|s| s.irradiance.to_array().to_vec())
    }

    /// The first sun's (elevation, compass azimuth) in degrees above the observer's horizon,
    /// however the scene places it (angles, direction or position).
    #[getter]
    fn sun_elevation_azimuth_deg(&self) -> Option<(f64, f64)> {
        self.scene.resolved_suns().first().map(|s| {
            let d = s.direction;
            (d.z.clamp(-1.0, 1.0).asin().to_degrees(), d.x.atan2(d.y).to_degrees().rem_euclid(360.0))
        })
    }
}

/// A Python value as a TOML value, for `set(path, value)`.
fn toml_from_python(path: &str, v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    let bad = || {
        let shown = v.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into());
        to_py(Error::invalid(path, shown, "a bool, int, float, str, sequence or dict"))
    };
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_cow()?.into_owned()));
    }
    // Integers (Python's and numpy's) keep their type: `camera.width` wants an integer.
    if let Ok(i) = v.extract::<i64>() {
        return Ok(toml::Value::Integer(i));
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(toml::Value::Float(x));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, item) in d.iter() {
            let key: String = k.extract().map_err(|_| bad())?;
            t.insert(key.clone(), toml_from_python(&format!("{path}.{key}"), &item)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if let Ok(iter) = v.try_iter() {
        let mut a = Vec::new();
        for (k, item) in iter.enumerate() {
            a.push(toml_from_python(&format!("{path}[{k}]"), &item?)?);
        }
        return Ok(toml::Value::Array(a));
    }
    Err(bad())
}
