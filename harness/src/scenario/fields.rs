//! The machine's scalar parameters as scenario files name them, chosen by name: what
//! `sensitivity --parameter`, `update --parameter` and `[[updating.prior]]` select from. The
//! catalogue itself (field, unit, conversion, model parameter) is the scenario's
//! ([`crate::scenario::Field`], built as the file is read).

use covalid_model::sensitivity::{LimbScalar, Parameter};

use crate::scenario::Field;

/// The field of `parameter` in `fields`, if the scenario has it.
pub fn field(fields: &[Field], parameter: Parameter) -> Option<&Field> {
    fields.iter().find(|f| f.parameter == parameter)
}

/// The fields named (by their scenario path), in the catalogue's order, each once. `flag`
/// names the option in the message.
pub fn select(fields: &[Field], names: &[String], flag: &str) -> Result<Vec<Parameter>, String> {
    let mut wanted = Vec::new();
    for name in names {
        let found = fields.iter().find(|f| f.path == *name).ok_or_else(|| {
            let written: Vec<&str> = fields
                .iter()
                .filter(|f| f.written)
                .map(|f| f.path.as_str())
                .collect();
            format!(
                "{flag} = '{name}' is not allowed: a scalar of the machine by its scenario field, \
                 as written ({}), or one limb's copy of a shared value (limbs.N. and the field \
                 after limb.)",
                written.join(", ")
            )
        })?;
        wanted.push(found.parameter);
    }
    Ok(fields
        .iter()
        .map(|f| f.parameter)
        .filter(|p| wanted.contains(p))
        .fold(Vec::new(), |mut out, p| {
            if !out.contains(&p) {
                out.push(p);
            }
            out
        }))
}

/// The fields written in the file (a shared value once, a limb's own values), in order.
pub fn written(fields: &[Field]) -> Vec<Parameter> {
    fields
        .iter()
        .filter(|f| f.written)
        .map(|f| f.parameter)
        .collect()
}

/// Every joint and rail spring component as written (the A3: the nine S-joint components,
/// k_r1 and k_r2: 15).
pub fn joint_stiffnesses(fields: &[Field]) -> Vec<Parameter> {
    fields
        .iter()
        .filter(|f| {
            f.written
                && matches!(
                    f.parameter,
                    Parameter::Limbs {
                        scalar: LimbScalar::Spring { .. },
                        ..
                    }
                )
        })
        .map(|f| f.parameter)
        .collect()
}

/// The item of `field` in a scenario's TOML document, to be set: the key its path names (a
/// limb's copy of a shared value, `limbs.N.*` not in the file, gets a table of its own; a
/// component of an array field, `...[k]`, is its array's entry). Used by `update --out` and
/// by design studies, which write a value in the field's file unit there.
pub fn item_mut<'a>(
    doc: &'a mut toml_edit::DocumentMut,
    field: &Field,
) -> Result<&'a mut toml_edit::Item, String> {
    let (path, index) = match field.path.split_once('[') {
        Some((head, tail)) => (head, tail.trim_end_matches(']').parse::<usize>().ok()),
        None => (field.path.as_str(), None),
    };
    let mut item = doc.as_item_mut();
    for k in path.split('.') {
        // Indexing creates a missing key as a table; a key that holds a value cannot be
        // indexed (toml_edit would panic), which no catalogue path asks but is refused anyway.
        if !(item.is_none() || item.is_table_like()) {
            return Err(format!(
                "{}: '{k}' is reached through a value, not a table, in the scenario's text",
                field.path
            ));
        }
        item = &mut item[k];
    }
    if let Some(k) = index {
        item = item
            .get_mut(k)
            .ok_or_else(|| format!("{} is not in the scenario's text", field.path))?;
    }
    Ok(item)
}
