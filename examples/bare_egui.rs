//! The floor under the viewer's frame time: a bare eframe (wgpu) window that
//! only shows a label and repaints continuously. Prints the median and 99th
//! percentile frame time after `N` frames (default 200).
//!
//! `xvfb-run -a -s "-screen 0 1280x800x24" cargo run --release --example bare_egui -- 1280 800 200`
#![allow(clippy::unwrap_used)] // a benchmark or example that fails should stop with the error

use std::time::Instant;

struct Bare {
    last: Option<Instant>,
    ms: Vec<f64>,
    n: usize,
}

impl eframe::App for Bare {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let now = Instant::now();
        if let Some(l) = self.last {
            self.ms.push(now.duration_since(l).as_secs_f64() * 1e3);
        }
        self.last = Some(now);
        egui::CentralPanel::default().show(ui, |ui| ui.label("bare egui frame"));
        if self.ms.len() == self.n {
            let mut v = self.ms[10..].to_vec();
            v.sort_by(f64::total_cmp);
            println!(
                "{{\"frames\": {}, \"frame_ms_median\": {:.2}, \"frame_ms_p99\": {:.2}}}",
                v.len(),
                v[v.len() / 2],
                v[(v.len() - 1) * 99 / 100]
            );
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
        ui.ctx().request_repaint();
    }
}

fn main() -> eframe::Result {
    let args: Vec<f32> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let (w, h, n) = (
        *args.first().unwrap_or(&1280.0),
        *args.get(1).unwrap_or(&800.0),
        *args.get(2).unwrap_or(&200.0) as usize,
    );
    let mut native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size([w, h]),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    native.wgpu_options.surface.present_mode = wgpu::PresentMode::AutoNoVsync;
    native.dithering = std::env::var_os("DITHER").is_some();
    eframe::run_native(
        "bare egui",
        native,
        Box::new(move |_| {
            Ok(Box::new(Bare {
                last: None,
                ms: Vec::new(),
                n: n.max(20),
            }))
        }),
    )
}
