"""Tests of the audit folder (verification.audit, tafsm audit)."""
