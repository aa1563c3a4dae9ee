/// @file seat_port.h
/// The STM32F405 seat-ECU port's glue between the board drivers and the application (main.c).
#ifndef SEAT_PORT_H
#define SEAT_PORT_H

/// Interrupt priorities (0 = highest; 4 bits). CAN RX preempts the tick so that frames are never lost
/// while the application runs; TX completion, CAN status change and the tick share one level so the
/// TX queue needs no locking.
#define PORT_PRIO_CAN_RX 4u
#define PORT_PRIO_TICK 8u

/// Fault path: mask interrupts, set the damper to the failsafe C_semi, abort CAN transmission and
/// spin without kicking the watchdog, so that the IWDG resets the MCU. Never returns.
_Noreturn void port_fault_failsafe(void);

/// The 1 kHz tick (TIM6 update interrupt): drain received frames into the application, then tick it.
void TIM6_DAC_IRQHandler(void);

#endif
