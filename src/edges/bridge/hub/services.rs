//! Services: rosapi's, the twin's and those clients advertise; a call
//! carried to whoever provides it (answered here, handed to the twin, or
//! forwarded to the providing client and kept until it answers), and the
//! answer sent back as a `service_response`.

use std::sync::Arc;
use std::time::Duration;

use serde_json::Value;
use tokio::sync::oneshot;

use crate::edges::bridge::error::{CallError, HubError, OpError};
use crate::edges::bridge::hub::state::{
    ClientId, Hub, PendingCall, Provider, ServiceEntry, TwinRequest,
};
use crate::edges::bridge::names::{BRIDGE_NODE, canonical};
use crate::edges::bridge::protocol;
use crate::edges::bridge::queue::Outgoing;
use crate::edges::bridge::rosapi;
use crate::rosmsg::schema::ServiceDef;
use crate::rosmsg::{Flavor, json, registry};

/// How long a call to the twin may take.
const CALL_TIMEOUT: Duration = Duration::from_secs(10);

impl Hub {
    /// Declares one of the twin's services.
    pub fn advertise_twin_service(
        &self,
        service: &str,
        ty: &str,
        node: &str,
    ) -> Result<(), HubError> {
        let def = registry()
            .service(ty)
            .ok_or_else(|| HubError::UnknownServiceType(ty.to_string()))?;
        self.lock().services.insert(
            canonical(service),
            ServiceEntry {
                def,
                provider: Provider::Twin,
                node: node.to_string(),
            },
        );
        Ok(())
    }

    /// A client becomes the provider of `service` (unless someone else is).
    pub(super) fn client_advertise_service(
        &self,
        client: ClientId,
        service: &str,
        ty: &str,
    ) -> Result<(), OpError> {
        let def = registry().service(ty);
        let mut st = self.lock();
        match (def, st.services.get(&canonical(service))) {
            (None, _) => Err(OpError::UnknownType {
                op: "advertise_service",
                name: service.to_string(),
                ty: ty.to_string(),
            }),
            (_, Some(e)) if e.provider != Provider::Client(client) => {
                Err(OpError::AlreadyProvided {
                    service: service.to_string(),
                    node: e.node.clone(),
                })
            }
            (Some(def), _) => {
                st.services.insert(
                    canonical(service),
                    ServiceEntry {
                        def,
                        provider: Provider::Client(client),
                        node: BRIDGE_NODE.to_string(),
                    },
                );
                Ok(())
            }
        }
    }

    /// A client stops providing `service` (if it does).
    pub(super) fn client_unadvertise_service(&self, client: ClientId, service: &str) {
        let mut st = self.lock();
        let key = canonical(service);
        if st
            .services
            .get(&key)
            .is_some_and(|e| e.provider == Provider::Client(client))
        {
            st.services.remove(&key);
        }
    }

    /// A client calls a service; the answer goes to its queue.
    pub(super) fn call(&self, client: ClientId, id: Option<Value>, service: &str, args: Value) {
        let key = canonical(service);
        let fail = |e: CallError| self.reply(client, failure_frame(service, id.as_ref(), &e));
        let found = self
            .lock()
            .services
            .get(&key)
            .map(|e| (e.def, e.provider.clone()));
        let Some((def, provider)) = found else {
            return fail(CallError::NoService(key));
        };
        let args = match args {
            Value::Array(list) => Value::Object(
                def.request
                    .fields
                    .iter()
                    .zip(list)
                    .map(|(f, v)| (f.name.clone(), v))
                    .collect(),
            ),
            other => other,
        };
        let request = match json::normalize(registry(), &def.request, &args, self.now()) {
            Ok(r) => r,
            Err(source) => {
                return fail(CallError::BadArguments {
                    service: key,
                    source,
                });
            }
        };
        let call = Call {
            client,
            id,
            service,
            def,
        };
        match provider {
            Provider::Rosapi => {
                let answer = rosapi::answer(self, &key, &request);
                self.respond(client, call.id.as_ref(), service, def, answer);
            }
            Provider::Twin => self.call_twin(call, key, request),
            Provider::Client(provider) => self.call_client(call, provider, &key, &request),
        }
    }

    /// Hands a call to the twin; its answer is awaited on the runtime.
    fn call_twin(&self, call: Call<'_>, key: String, request: Value) {
        let (tx, rx) = oneshot::channel();
        let sent = self.to_twin(TwinRequest::Call {
            service: key.clone(),
            request,
            reply: tx,
        });
        if let Err(source) = sent {
            let e = CallError::Twin {
                service: key,
                source,
            };
            let frame = failure_frame(call.service, call.id.as_ref(), &e);
            return self.reply(call.client, frame);
        }
        let Some(rt) = self.runtime() else {
            return;
        };
        let Some(queue) = self.queue_of(call.client) else {
            return;
        };
        let flavor = self.flavor();
        let (service, id, def) = (call.service.to_string(), call.id, call.def);
        rt.spawn(async move {
            let answer = match tokio::time::timeout(CALL_TIMEOUT, rx).await {
                Ok(Ok(a)) => a,
                Ok(Err(_)) => Err(CallError::TwinStopped),
                Err(_) => Err(CallError::TwinTimeout(CALL_TIMEOUT.as_secs())),
            };
            let frame = response_frame(&service, id.as_ref(), def, answer, flavor);
            queue.push(Outgoing::Text(frame));
        });
    }

    /// Forwards a call to the client that provides the service; the call
    /// waits for its `service_response`.
    fn call_client(&self, call: Call<'_>, provider: ClientId, key: &str, request: &Value) {
        let (call_id, queue) = {
            let mut st = self.lock();
            st.next_call += 1;
            let call_id = format!("service_request:{key}:{}", st.next_call);
            st.calls.insert(
                call_id.clone(),
                PendingCall {
                    caller: call.client,
                    id: call.id,
                    service: call.service.to_string(),
                    def: call.def,
                },
            );
            let queue = st.clients.get(&provider).map(|p| Arc::clone(&p.queue));
            (call_id, queue)
        };
        if let Some(queue) = queue {
            let frame = protocol::call_service(key, &call_id, request);
            queue.push(Outgoing::Text(frame));
        }
    }

    /// A providing client answers a call forwarded to it.
    pub(super) fn provider_answer(
        &self,
        id: Option<Value>,
        result: bool,
        values: Value,
    ) -> Result<(), OpError> {
        let key = id
            .as_ref()
            .and_then(Value::as_str)
            .unwrap_or("")
            .to_string();
        let pending = self.lock().calls.remove(&key);
        let Some(call) = pending else {
            return Err(OpError::NoSuchCall(key));
        };
        let answer = if result {
            json::normalize(registry(), &call.def.response, &values, self.now())
                .map_err(CallError::ResponseMisfit)
        } else {
            let reason = values.as_str().unwrap_or("the service failed");
            Err(CallError::Refused(reason.to_string()))
        };
        self.respond(
            call.caller,
            call.id.as_ref(),
            &call.service,
            call.def,
            answer,
        );
        Ok(())
    }

    fn respond(
        &self,
        client: ClientId,
        id: Option<&Value>,
        service: &str,
        def: &ServiceDef,
        answer: Result<Value, CallError>,
    ) {
        let frame = response_frame(service, id, def, answer, self.flavor());
        self.reply(client, frame);
    }
}

/// A call as the client made it: who, its id, the service as written.
struct Call<'a> {
    client: ClientId,
    id: Option<Value>,
    service: &'a str,
    def: &'static ServiceDef,
}

/// A service answer as a frame: values rendered in the flavour on success,
/// the reason on failure.
fn response_frame(
    service: &str,
    id: Option<&Value>,
    def: &ServiceDef,
    answer: Result<Value, CallError>,
    flavor: Flavor,
) -> String {
    match answer {
        Ok(mut values) => {
            json::render(registry(), &def.response, &mut values, flavor, 0);
            protocol::service_response(service, id, true, values)
        }
        Err(e) => failure_frame(service, id, &e),
    }
}

/// A failed call's frame: the reason as its values.
fn failure_frame(service: &str, id: Option<&Value>, e: &CallError) -> String {
    protocol::service_response(service, id, false, Value::String(e.to_string()))
}
