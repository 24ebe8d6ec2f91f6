"""The runtime: the engine that ticks a checked motion, and the drivers it runs against.

Imported as `seatedwalk_dsl.runtime`. It consumes the IR (`seatedwalk_dsl.ir`) and
never the parser or the checker. The engine, the mock robot and the hardware
drivers arrive here in later work; nothing on the `sw lint` path imports this
package.
"""
