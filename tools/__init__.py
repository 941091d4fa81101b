"""cellwall.tools"""
