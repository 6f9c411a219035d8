//! The device: which adapter renders, and what it was granted.
//!
//! `--adapter hardware|software|auto` ([`Adapter`]): `Hardware` takes the
//! best hardware adapter (discrete, then integrated, then virtual) and
//! fails with one clear line if there is none; `Software` takes a software
//! rasteriser (Mesa's lavapipe on Vulkan, WARP on D3D12:
//! `DeviceType::Cpu`); `Auto` prefers hardware and falls back to software.
//! (Which *renderer* draws — lumo's CPU renderer or this GPU one — is
//! `--device cpu|gpu|auto`, lumo-app's `Device`; this is only which GPU
//! adapter the GPU renderer runs on.) The optional features the renderer
//! can use are requested only where the adapter has them, and
//! [`GrantedFeatures`] records which were.

use std::fmt;
use std::str::FromStr;

/// Which kind of graphics adapter the GPU renderer runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Adapter {
    /// A hardware GPU, or an error.
    Hardware,
    /// A software rasteriser (`DeviceType::Cpu`), or an error.
    Software,
    /// A hardware GPU if there is one, else a software adapter.
    #[default]
    Auto,
}

impl Adapter {
    pub const ALL: [Adapter; 3] = [Adapter::Hardware, Adapter::Software, Adapter::Auto];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Adapter::Hardware => "hardware",
            Adapter::Software => "software",
            Adapter::Auto => "auto",
        }
    }
}

impl FromStr for Adapter {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Adapter::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| format!("unknown adapter '{s}' (expected hardware, software or auto)"))
    }
}

impl fmt::Display for Adapter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why no device could be had; each a one-line message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GpuError {
    /// `--adapter hardware` and only software (or no) adapters.
    NoHardwareAdapter,
    /// `--adapter software` and no software adapter.
    NoSoftwareAdapter,
    /// No adapter of any kind (no Vulkan/Metal/D3D12 driver).
    NoAdapter,
    /// The adapter refused the device request.
    RequestDevice(String),
    /// A render could not be done as asked (an unsupported scene feature, a
    /// pipeline or read-back failure).
    Render(String),
    /// A window surface could not be created, configured or drawn to, or no
    /// adapter of the kind asked for can present to it.
    Surface(String),
}

impl fmt::Display for GpuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GpuError::NoHardwareAdapter => f.write_str("no hardware GPU adapter found (try --adapter software)"),
            GpuError::NoSoftwareAdapter => {
                f.write_str("no software (CPU) adapter found (install Mesa's lavapipe: mesa-vulkan-drivers)")
            }
            GpuError::NoAdapter => f.write_str(
                "no graphics adapter found (no Vulkan, Metal or D3D12 driver; on Linux install mesa-vulkan-drivers)",
            ),
            GpuError::RequestDevice(e) => write!(f, "could not open the graphics device: {e}"),
            GpuError::Render(e) => write!(f, "GPU render: {e}"),
            GpuError::Surface(e) => write!(f, "window surface: {e}"),
        }
    }
}

impl std::error::Error for GpuError {}

/// Optional features the renderer uses where they exist.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct GrantedFeatures {
    /// `@early_depth_test(force)` in fragment shaders.
    pub early_depth_test: bool,
    /// GPU timestamps for frame times.
    pub timestamp_query: bool,
    /// Fragment-shader invocation counts (overdraw).
    pub pipeline_statistics: bool,
    /// BC1–7 textures (BC6H cube maps as Bevy loads them; lavapipe and
    /// desktop GPUs have it, most phones and WebGL do not).
    pub bc_compression: bool,
}

impl GrantedFeatures {
    fn wanted(available: wgpu::Features) -> (wgpu::Features, GrantedFeatures) {
        let want = wgpu::Features::SHADER_EARLY_DEPTH_TEST
            | wgpu::Features::TIMESTAMP_QUERY
            | wgpu::Features::PIPELINE_STATISTICS_QUERY
            | wgpu::Features::TEXTURE_COMPRESSION_BC;
        let f = available & want;
        (
            f,
            GrantedFeatures {
                early_depth_test: f.contains(wgpu::Features::SHADER_EARLY_DEPTH_TEST),
                timestamp_query: f.contains(wgpu::Features::TIMESTAMP_QUERY),
                pipeline_statistics: f.contains(wgpu::Features::PIPELINE_STATISTICS_QUERY),
                bc_compression: f.contains(wgpu::Features::TEXTURE_COMPRESSION_BC),
            },
        )
    }
}

/// Whether a device type is a hardware GPU.
pub fn is_hardware(t: wgpu::DeviceType) -> bool {
    matches!(
        t,
        wgpu::DeviceType::DiscreteGpu | wgpu::DeviceType::IntegratedGpu | wgpu::DeviceType::VirtualGpu
    )
}

/// Preference rank of a hardware adapter (lower is better).
fn hardware_rank(t: wgpu::DeviceType) -> u8 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        _ => 2,
    }
}

/// The index of the adapter to use among adapters of types `types` (in
/// enumeration order, ties keep the first), or why there is none.
pub fn choose_adapter(types: &[wgpu::DeviceType], pref: Adapter) -> Result<usize, GpuError> {
    let best_hw = types
        .iter()
        .enumerate()
        .filter(|(_, &t)| is_hardware(t))
        .min_by_key(|(_, &t)| hardware_rank(t))
        .map(|(i, _)| i);
    let cpu = types.iter().position(|&t| t == wgpu::DeviceType::Cpu);
    match pref {
        Adapter::Hardware => best_hw.ok_or(GpuError::NoHardwareAdapter),
        Adapter::Software => cpu.ok_or(if types.is_empty() {
            GpuError::NoAdapter
        } else {
            GpuError::NoSoftwareAdapter
        }),
        // An adapter of type Other (unknown to the driver) is the last resort.
        Adapter::Auto => best_hw
            .or(cpu)
            .or(if types.is_empty() { None } else { Some(0) })
            .ok_or(GpuError::NoAdapter),
    }
}

/// An open device and what it is.
pub struct GpuContext {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub features: GrantedFeatures,
}

impl GpuContext {
    /// The instance every context uses: Vulkan, Metal and D3D12
    /// (`WGPU_BACKEND` overrides), with the window system's display
    /// connection when there will be a window (GLES needs it to present;
    /// Vulkan, Metal and D3D12 ignore it).
    pub fn instance(display: Option<Box<dyn wgpu::wgt::WgpuHasDisplayHandle>>) -> wgpu::Instance {
        let mut desc = Self::instance_descriptor();
        desc.display = display;
        wgpu::Instance::new(desc)
    }

    /// The backends a context may open: Vulkan, Metal and D3D12 natively
    /// (`WGPU_BACKEND` overrides); in a browser WebGPU, else WebGL2
    /// (wgpu's GL backend), whichever the page has.
    fn instance_descriptor() -> wgpu::InstanceDescriptor {
        let backends = if cfg!(target_arch = "wasm32") {
            wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL
        } else {
            wgpu::Backends::PRIMARY
        };
        wgpu::InstanceDescriptor {
            backends,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        }
        .with_env()
    }

    /// The instance a browser page uses: WebGPU where the browser gives an
    /// adapter (asking is asynchronous, hence this twin of
    /// [`GpuContext::instance`]), else WebGL2.
    pub async fn instance_for_web() -> wgpu::Instance {
        wgpu::util::new_instance_with_webgpu_detection(Self::instance_descriptor()).await
    }

    /// Open the adapter `pref` asks for, headless.
    pub fn new(pref: Adapter) -> Result<GpuContext, GpuError> {
        let instance = Self::instance(None);
        let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
        Self::open(instance, adapters, pref)
    }

    /// Open the adapter `pref` asks for among those that can present to
    /// `surface` (a window's), with the same feature requests as
    /// [`GpuContext::new`]. `instance` must be the one `surface` was made
    /// from: an adapter is only compatible with surfaces of its instance.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn for_surface(
        instance: wgpu::Instance,
        surface: &wgpu::Surface<'_>,
        pref: Adapter,
    ) -> Result<GpuContext, GpuError> {
        pollster::block_on(Self::for_surface_async(instance, surface, pref))
    }

    /// [`GpuContext::for_surface`] as a future: what a browser page awaits
    /// (it cannot block), and what the desktop blocks on.
    pub async fn for_surface_async(
        instance: wgpu::Instance,
        surface: &wgpu::Surface<'_>,
        pref: Adapter,
    ) -> Result<GpuContext, GpuError> {
        let all = instance.enumerate_adapters(wgpu::Backends::all()).await;
        let any = !all.is_empty();
        let adapters: Vec<wgpu::Adapter> = all.into_iter().filter(|a| a.is_surface_supported(surface)).collect();
        if any && adapters.is_empty() {
            return Err(GpuError::Surface(
                "no graphics adapter can present to this window".into(),
            ));
        }
        Self::open_async(instance, adapters, pref).await
    }

    /// Choose among `adapters` ([`choose_adapter`]) and open a device with
    /// the optional features it has ([`GrantedFeatures`]).
    fn open(instance: wgpu::Instance, adapters: Vec<wgpu::Adapter>, pref: Adapter) -> Result<GpuContext, GpuError> {
        pollster::block_on(Self::open_async(instance, adapters, pref))
    }

    async fn open_async(
        instance: wgpu::Instance,
        adapters: Vec<wgpu::Adapter>,
        pref: Adapter,
    ) -> Result<GpuContext, GpuError> {
        let types: Vec<wgpu::DeviceType> = adapters.iter().map(|a| a.get_info().device_type).collect();
        let index = choose_adapter(&types, pref)?;
        let adapter = adapters.into_iter().nth(index).ok_or(GpuError::NoAdapter)?;
        let info = adapter.get_info();
        let (required_features, features) = GrantedFeatures::wanted(adapter.features());
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("lumo"),
                required_features,
                required_limits: adapter.limits(),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::RequestDevice(e.to_string()))?;
        Ok(GpuContext {
            instance,
            adapter,
            device,
            queue,
            info,
            features,
        })
    }

    /// Whether this is a software adapter.
    pub fn is_software(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
    }

    /// One line naming the adapter, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Cpu, Vulkan)".
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?})",
            self.info.name, self.info.device_type, self.info.backend
        )
    }
}

/// The error `scope` caught (pipeline creation's validation, say), as a
/// line. On the desktop the answer is waited for. A browser answers with
/// a promise that only resolves once control returns to its event loop,
/// which blocking would never do: there the error is written to the
/// console when it arrives (and the device's uncaptured-error handler
/// sees what later use of the broken object causes), and `None` is
/// returned now.
pub fn scope_error(scope: wgpu::ErrorScopeGuard) -> Option<String> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        pollster::block_on(scope.pop()).map(|e| e.to_string())
    }
    #[cfg(target_arch = "wasm32")]
    {
        // Popped now (scopes pop in reverse order of their pushes), the
        // answer awaited later.
        let answer = scope.pop();
        wasm_bindgen_futures::spawn_local(async move {
            if let Some(e) = answer.await {
                web_sys::console::error_1(&format!("lumo: GPU error: {e}").into());
            }
        });
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wgpu::DeviceType::*;

    #[test]
    fn choice_prefers_hardware_and_explains_its_absence() {
        assert_eq!(choose_adapter(&[Cpu, IntegratedGpu, DiscreteGpu], Adapter::Auto), Ok(2));
        assert_eq!(choose_adapter(&[Cpu, IntegratedGpu], Adapter::Hardware), Ok(1));
        assert_eq!(choose_adapter(&[DiscreteGpu, Cpu], Adapter::Software), Ok(1));
        assert_eq!(choose_adapter(&[Cpu], Adapter::Auto), Ok(0));
        assert_eq!(
            choose_adapter(&[Cpu], Adapter::Hardware),
            Err(GpuError::NoHardwareAdapter)
        );
        assert_eq!(
            choose_adapter(&[DiscreteGpu], Adapter::Software),
            Err(GpuError::NoSoftwareAdapter)
        );
        assert_eq!(choose_adapter(&[], Adapter::Auto), Err(GpuError::NoAdapter));
        assert_eq!(choose_adapter(&[], Adapter::Hardware), Err(GpuError::NoHardwareAdapter));
        assert_eq!(
            GpuError::NoHardwareAdapter.to_string(),
            "no hardware GPU adapter found (try --adapter software)"
        );
        for p in ["hardware", "software", "auto"] {
            assert_eq!(p.parse::<Adapter>().unwrap().to_string(), p);
        }
        assert!("gpu".parse::<Adapter>().is_err());
    }
}
