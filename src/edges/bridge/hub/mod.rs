//! The meeting point of the twin and its clients: topics (who publishes,
//! who subscribes, the last latched message), services (rosapi, the twin's,
//! or a client's), and each client's send queue. The twin publishes here
//! without waiting; a client's operations are carried out here and answered
//! through its queue. Nothing here touches a socket.
//!
//! The parts: `state` (the tables and their lock), `topics`,
//! `services` (and calls), `clients` (connections, status, fragments)
//! and `graph` (what rosapi answers from). A frame is read and routed
//! to them here.

mod clients;
mod graph;
mod services;
mod state;
mod topics;

#[cfg(test)]
mod tests;

use serde_json::Value;

use crate::edges::bridge::error::OpError;
use crate::edges::bridge::protocol::{self, ClientOp, Level};

pub use clients::Departure;
pub use state::{ClientId, Hub, HubConfig, TwinRequest};

impl Hub {
    /// Carries out one frame from `client` (text or binary, both JSON).
    pub fn handle(&self, client: ClientId, frame: &[u8]) {
        match read(frame) {
            Ok(op) => self.dispatch(client, op),
            Err(e) => self.report(client, Level::Error, &e),
        }
    }

    fn dispatch(&self, client: ClientId, op: ClientOp) {
        let result = match op {
            ClientOp::Advertise { topic, ty, .. } => self.client_advertise(client, &topic, &ty),
            ClientOp::Unadvertise { topic, .. } => {
                self.client_unadvertise(client, &topic);
                Ok(())
            }
            ClientOp::Publish { topic, msg, ty, .. } => {
                self.client_publish(client, &topic, &msg, ty.as_deref())
            }
            ClientOp::Subscribe {
                id,
                topic,
                ty,
                options,
            } => self.client_subscribe(client, id, &topic, ty.as_deref(), options),
            ClientOp::Unsubscribe { id, topic } => {
                self.client_unsubscribe(client, id, &topic);
                Ok(())
            }
            ClientOp::CallService { id, service, args } => {
                self.call(client, id, &service, args);
                Ok(())
            }
            ClientOp::ServiceResponse { id, result, values } => {
                self.provider_answer(id, result, values)
            }
            ClientOp::AdvertiseService { service, ty } => {
                self.client_advertise_service(client, &service, &ty)
            }
            ClientOp::UnadvertiseService { service } => {
                self.client_unadvertise_service(client, &service);
                Ok(())
            }
            ClientOp::SetLevel { level, .. } => {
                self.set_level(client, level);
                Ok(())
            }
            ClientOp::Fragment {
                id,
                data,
                num,
                total,
            } => self.fragment(client, &id, data, num, total),
        };
        if let Err(e) = result {
            self.report(client, Level::Error, &e);
        }
    }
}

/// A frame's operation: UTF-8 JSON, an object, a valid operation.
fn read(frame: &[u8]) -> Result<ClientOp, OpError> {
    let text = std::str::from_utf8(frame).map_err(|_| OpError::NotUtf8)?;
    let value: Value = serde_json::from_str(text).map_err(OpError::NotJson)?;
    if !value.is_object() {
        return Err(OpError::NotObject);
    }
    Ok(protocol::parse(&value)?)
}
