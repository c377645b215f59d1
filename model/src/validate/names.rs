//! What the joint tables share: one namespace of names across real and virtual joints (with
//! `"base"` reserved), and the resolution of a reference (`after`, `control_point.frame`) to
//! the base or a real joint.

use std::collections::HashMap;

use super::Collector;
use crate::ident::is_text_direction_codepoint;
use crate::model::Attachment;
use crate::spec::RobotSpec;

/// The joint names seen so far, each with the table that used it first.
#[derive(Default)]
pub(super) struct Names {
    first_use: HashMap<String, String>,
}

impl Names {
    /// Checks one joint's `name` (at `field`, `joints[2].name` say) and records it.
    pub(super) fn check(&mut self, c: &mut Collector<'_>, span: usize, field: String, name: &str) {
        if name.is_empty() {
            c.error(Some(span), field, "empty name");
        } else if name.chars().any(char::is_control) {
            c.error(
                Some(span),
                field,
                format!("{name:?} contains a control character: use letters, digits and '_'"),
            );
        } else if let Some(ch) = name.chars().find(|&ch| is_text_direction_codepoint(ch)) {
            c.error(
                Some(span),
                field,
                format!(
                    "{name:?} contains the text-direction codepoint U+{:04X}, which rustc refuses in the generated file's comments: use letters, digits and '_'",
                    ch as u32
                ),
            );
        } else if name == "base" {
            c.error(
                Some(span),
                field,
                "\"base\" is reserved for the base frame; choose another name",
            );
        } else if let Some(first) = self.first_use.get(name) {
            c.error(
                Some(span),
                field,
                format!("duplicate name {name:?} (already used by {first})"),
            );
        } else {
            self.first_use.insert(
                name.to_string(),
                field.trim_end_matches(".name").to_string(),
            );
        }
    }
}

/// Resolves the names a table refers to: `"base"` or a real joint.
pub(super) struct JointRefs<'s> {
    spec: &'s RobotSpec,
    real_index: HashMap<&'s str, usize>,
    virtual_names: Vec<&'s str>,
}

impl<'s> JointRefs<'s> {
    /// The real joints' indices (the last one wins for a duplicated name, which is an error
    /// anyway) and the virtual joints' names.
    pub(super) fn new(spec: &'s RobotSpec) -> Self {
        JointRefs {
            spec,
            real_index: spec
                .joints
                .iter()
                .enumerate()
                .map(|(i, j)| (j.get_ref().name.as_str(), i))
                .collect(),
            virtual_names: spec
                .virtual_joints
                .iter()
                .map(|v| v.get_ref().name.as_str())
                .collect(),
        }
    }

    /// `name` as an attachment, or an error at `field` and `None`.
    pub(super) fn resolve(
        &self,
        c: &mut Collector<'_>,
        span: usize,
        field: String,
        name: &str,
    ) -> Option<Attachment> {
        if name == "base" {
            Some(Attachment::Base)
        } else if let Some(&i) = self.real_index.get(name) {
            Some(Attachment::Joint(i))
        } else if self.virtual_names.contains(&name) {
            c.error(
                Some(span),
                field,
                format!(
                    "{name:?} is a virtual joint; name \"base\" or a real joint (virtual joints ride on real links)"
                ),
            );
            None
        } else {
            let known: Vec<&str> = self
                .spec
                .joints
                .iter()
                .map(|j| j.get_ref().name.as_str())
                .collect();
            c.error(
                Some(span),
                field,
                format!(
                    "names no joint: {name:?} (expected \"base\" or one of {})",
                    known.join(", ")
                ),
            );
            None
        }
    }
}
