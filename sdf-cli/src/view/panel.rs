//! The panel over the picture: the view and the method, a slider for every parameter, the
//! figures, the last error, and the ray a click traced (its steps and the chapter's figure).

use egui::{Color32, Pos2, Stroke};
use sdf_runtime::march::Method;

use super::session::Session;
use crate::render::ViewKind;

/// What the panel asks for; the window carries it out after the frame.
pub enum Action {
    Kind(ViewKind),
    Method(Method),
    Param(usize, f32),
}

/// The figures of the line at the top of the panel.
pub struct Figures {
    pub gpu_ms: Option<f64>,
    pub fps: Option<f64>,
    pub adapter: String,
    pub continuous: bool,
}

/// The fonts: egui 0.38's own fonts crate is not in the registry here, so the same fonts
/// come from its 0.37 release.
pub fn fonts() -> egui::FontDefinitions {
    use std::sync::Arc;
    let mut fonts = egui::FontDefinitions::empty();
    for (name, bytes) in [
        ("Ubuntu-Light", epaint_default_fonts::UBUNTU_LIGHT),
        ("Hack", epaint_default_fonts::HACK_REGULAR),
    ] {
        fonts
            .font_data
            .insert(name.into(), Arc::new(egui::FontData::from_static(bytes)));
    }
    fonts.families.insert(
        egui::FontFamily::Proportional,
        vec!["Ubuntu-Light".into(), "Hack".into()],
    );
    fonts.families.insert(
        egui::FontFamily::Monospace,
        vec!["Hack".into(), "Ubuntu-Light".into()],
    );
    fonts
}

/// Draws the panel (unless hidden) and the mark of the traced pixel; returns what was asked.
pub fn show(
    ctx: &egui::Context,
    session: &Session,
    figures: &mut Figures,
    visible: bool,
) -> Vec<Action> {
    let mut actions = Vec::new();
    if let Some(t) = &session.traced {
        let ppp = ctx.pixels_per_point();
        let at = Pos2::new(
            (t.pixel.0 as f32 + 0.5) / ppp,
            (t.pixel.1 as f32 + 0.5) / ppp,
        );
        let painter = ctx.layer_painter(egui::LayerId::new(
            egui::Order::Background,
            egui::Id::unique("traced pixel"),
        ));
        painter.circle_stroke(at, 6.0, Stroke::new(2.0, Color32::from_rgb(230, 60, 60)));
    }
    if !visible {
        return actions;
    }
    egui::Window::new("sdf view")
        .default_pos([8.0, 8.0])
        .default_width(300.0)
        .resizable(false)
        .vscroll(true)
        .frame(egui::Frame::window(&ctx.global_style()).fill(Color32::from_black_alpha(200)))
        .show(ctx, |ui| {
            ui.label(&session.name);
            ui.monospace(figures_line(session, figures));
            if let Some(error) = &session.error {
                ui.colored_label(Color32::from_rgb(255, 110, 110), "the file has an error; the last good picture stays:");
                ui.label(egui::RichText::new(error).monospace().color(Color32::from_rgb(255, 190, 190)));
            } else if session.building {
                ui.label("compiling…");
            }
            ui.separator();
            let mut kind = session.kind;
            egui::ComboBox::from_label("view (1-6)")
                .selected_text(kind.name())
                .show_ui(ui, |ui| {
                    for k in ViewKind::ALL {
                        ui.selectable_value(&mut kind, k, k.name());
                    }
                });
            if kind != session.kind {
                actions.push(Action::Kind(kind));
            }
            let mut method = session.method();
            egui::ComboBox::from_label("method (m)")
                .selected_text(method.name())
                .show_ui(ui, |ui| {
                    for m in Method::ALL {
                        ui.selectable_value(&mut method, m, m.name());
                    }
                });
            if method != session.method() {
                actions.push(Action::Method(method));
            }
            for (i, p) in session.program.params().iter().enumerate() {
                let mut value = session.param_value(i);
                let label = match i == session.selected {
                    true => format!("{} ([ ] - =)", p.name),
                    false => p.name.clone(),
                };
                let slider = egui::Slider::new(&mut value, p.range.min..=p.range.max).text(label);
                if ui.add(slider).changed() {
                    actions.push(Action::Param(i, value));
                }
            }
            ui.checkbox(&mut figures.continuous, "draw continuously (c), for frames a second");
            ui.separator();
            match &session.traced {
                Some(t) => traced(ui, t),
                None => {
                    ui.label("click the picture to trace a pixel's ray");
                }
            }
            ui.separator();
            ui.small("drag: orbit · right drag: pan · wheel: zoom · r: reset · s: save PNG · p: print the render command · Tab: panel · Esc: quit");
        });
    actions
}

fn figures_line(session: &Session, f: &Figures) -> String {
    let ms = f.gpu_ms.map_or("–".into(), |ms| format!("{ms:.3}"));
    let fps = match (f.continuous, f.fps) {
        (true, Some(fps)) => format!("{fps:.0}"),
        _ => "– (on demand)".into(),
    };
    let evals = session
        .sampled_evaluations
        .map_or("…".into(), |e| format!("{e:.1}"));
    format!(
        "GPU {ms} ms a frame · {fps} fps\n{evals} evaluations a pixel (sampled)\n{} · {}",
        f.adapter,
        session.method().name()
    )
}

/// The traced ray: its outcome, its steps, and the chapter's figure.
fn traced(ui: &mut egui::Ui, t: &super::session::Traced) {
    let (x, y) = t.pixel;
    ui.label(format!(
        "pixel {x}, {y}: {} at t = {:.4} after {} steps (CPU mirror)",
        t.trace.ray.outcome.name(),
        t.trace.ray.t,
        t.trace.ray.steps
    ));
    let figure = &t.figure;
    let width = ui.available_width().max(200.0);
    let scale = width / figure.width as f32;
    let (rect, _) = ui.allocate_exact_size(
        egui::vec2(width, figure.height as f32 * scale),
        egui::Sense::hover(),
    );
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 0.0, Color32::from_rgb(252, 252, 252));
    let at = |(a, b): (f64, f64)| rect.min + egui::vec2(a as f32 * scale, b as f32 * scale);
    for [a, b] in &figure.outline {
        painter.line_segment(
            [at(*a), at(*b)],
            Stroke::new(1.5, Color32::from_rgb(51, 51, 51)),
        );
    }
    painter.line_segment(
        [at(figure.ray[0]), at(figure.ray[1])],
        Stroke::new(1.0, Color32::from_rgb(204, 51, 51)),
    );
    for (i, &(c, r)) in figure.steps.iter().enumerate() {
        let blue = Color32::from_rgb(51, 102, 204);
        painter.circle(
            at(c),
            r as f32 * scale,
            blue.gamma_multiply(0.06),
            Stroke::new(1.0, blue),
        );
        painter.circle_filled(at(c), 2.0, Color32::from_rgb(204, 51, 51));
        if i < crate::svg::LABELLED {
            painter.text(
                at(c) - egui::vec2(0.0, 8.0),
                egui::Align2::CENTER_BOTTOM,
                (i + 1).to_string(),
                egui::FontId::proportional(10.0),
                Color32::from_rgb(51, 51, 51),
            );
        }
    }
    egui::ScrollArea::vertical()
        .max_height(120.0)
        .show(ui, |ui| {
            if t.trace.start > 0.0 {
                ui.monospace(format!(
                    "pre-pass: the tile's cone reached t = {:.3}",
                    t.trace.start
                ));
            }
            for (i, s) in t.trace.samples.iter().enumerate() {
                ui.monospace(format!(
                    "step {:>3} | distance {:.4} | t {:.4}",
                    i + 1,
                    s.d,
                    s.t
                ));
            }
        });
}
