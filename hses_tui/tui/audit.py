"""The audit trail moved to ``hses_tui.session.audit`` (the core writes it, without Textual)."""

from hses_tui.session.audit import AUDIT_FILE, AuditRecord, AuditTrail

__all__ = ["AUDIT_FILE", "AuditRecord", "AuditTrail"]
